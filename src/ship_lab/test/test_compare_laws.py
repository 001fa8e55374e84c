"""compare_laws: KPI table, files and honest gaps, on short in-process runs."""

import csv
import json
import os

import pytest

from ship_common.params import ParameterError
from ship_lab.compare_laws import main, markdown_table, parse_set, run_one


def test_overrides_are_parsed_and_checked():
    assert parse_set(['ship_sim.model_variant=consistent', 'heading_autopilot.ref_omega=0.5']) \
        == {'ship_sim': {'model_variant': 'consistent'}, 'heading_autopilot': {'ref_omega': 0.5}}
    for bad in ('ship_sim.model_variant', 'nosuchnode.x=1', 'vf_guidance.deltaa=3',
                'vf_guidance.guidance_law=los', 'vf_guidance.odom_timeout=2'):
        with pytest.raises(ParameterError):
            parse_set([bad])


def test_bad_arguments_exit_2(tmp_path, capsys):
    assert main(['--scenarios', 'no_such_scenario', '--out', str(tmp_path)]) == 2
    assert main(['--set', 'vf_guidance.delta=-1', '--out', str(tmp_path)]) == 2
    assert 'delta' in capsys.readouterr().err


def test_table_files_and_missing_values(tmp_path, capsys):
    # 60 s of no_current: no law completes, so time to complete is n/a, never a number; the
    # vector field is not yet within 1 m (approach 66.8 s in the full run), LOS is (57.7 s).
    rc = main(['--scenarios', 'no_current', '--laws', 'vector_field', 'los',
               '--set', 'mission.time_limit=60', '--out', str(tmp_path)])
    assert rc == 0
    printed = capsys.readouterr().out
    assert '| no_current | los | time limit (60 s) | n/a |' in printed
    rows = json.load(open(tmp_path / 'kpi.json'))
    assert [r['law'] for r in rows] == ['vector_field', 'los']
    assert rows[0]['time_to_complete_s'] is None and rows[0]['approach_time_s'] is None
    assert rows[1]['approach_time_s'] == pytest.approx(57.7, rel=0.1)
    # Each n/a says why, under the table and in kpi.json.
    limit = 'the mission did not complete (sim-time limit 60 s reached before completion)'
    assert rows[0]['missing'] == {'time_to_complete_s': limit,
                                  'approach_time_s': 'never within 1 m of the path',
                                  'cte_rms_after_approach_m': 'never within 1 m of the path',
                                  'cte_max_after_approach_m': 'never within 1 m of the path'}
    assert rows[1]['missing'] == {'time_to_complete_s': limit}
    assert 'n/a: no_current / los, time to complete [s]: ' + limit in printed.splitlines()
    assert ('n/a: no_current / vector_field, approach [s]: never within 1 m of the path'
            in printed.splitlines())
    assert 'n/a: no_current / los' in (tmp_path / 'kpi.md').read_text()
    # What ended each run, in full, as data and under the table.
    assert [r['reason_kind'] for r in rows] == ['time_limit', 'time_limit']
    assert ('no_current / los: sim-time limit 60 s reached before completion'
            in printed.splitlines())
    with open(tmp_path / 'kpi.csv') as f:
        assert [r['law'] for r in csv.DictReader(f)] == ['vector_field', 'los']
    for name in ('kpi.md', 'no_current_trajectory.png', 'no_current_cte_rudder.png'):
        assert os.path.getsize(tmp_path / name) > 0


def test_an_infeasible_mission_is_labelled_by_its_real_reason(tmp_path, capsys):
    rc = main(['--scenarios', 'paper_literal_current', '--laws', 'los', '--out', str(tmp_path)])
    assert rc == 0
    printed = capsys.readouterr().out
    assert '| paper_literal_current | los | infeasible (70 s) |' in printed
    line = [s for s in printed.splitlines() if s.startswith('paper_literal_current / los: ')]
    assert line and 'infeasible leg 6 (359 deg): along-track speed over ground 0.01' in line[0]
    row = json.load(open(tmp_path / 'kpi.json'))[0]
    assert row['reason_kind'] == 'infeasible' and row['reason'].startswith('infeasible leg 6')


def test_laws_differ_where_they_should():
    # Same start, 200 s: LOS reaches the 1 m band before the vector field (steeper near the
    # path: atan(y/D) > atan((y/D)^theta) for |y| < D); pinned from the full runs (53.2 s vs
    # 64.0 s on paper_straight, README).
    vf = run_one('paper_straight', 'vector_field', {'mission': {'time_limit': 200.0}})
    los = run_one('paper_straight', 'los', {'mission': {'time_limit': 200.0}})
    assert vf.kpis['approach_time_s'] == pytest.approx(64.0, rel=0.1)
    assert los.kpis['approach_time_s'] == pytest.approx(53.2, rel=0.1)
    assert 'vector_field' in markdown_table([vf, los])
