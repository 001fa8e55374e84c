"""Campaign specs, outcome classes, and campaigns on a local and on an external Dask cluster."""

import math
import os
import re
import shutil
import socket
import subprocess
import sys
import time

import numpy as np
import pyarrow.parquet as pq
import pytest

from ship_lab.campaign import (classify, expand_spec, KIND_OF, main, OUTCOME_COLOURS, OUTCOMES,
                               OUTCOMES_OF, plot_failure_map, plot_kpis, SpecError, summary)
from ship_mission.time_series import REASON_KINDS, TimeSeries
from waypoint_manager.mission_check import heading_loops_per_leg as heading_loops

TINY = """base: paper_straight
sampling: grid
time_limit: 80.0
axes:
  psi0_deg: [26.0, 150.0]
  current_speed: [0.0, 0.4]
  guidance_law: [vector_field, los]
"""


def test_grid_and_random_expansion():
    _, runs, opts = expand_spec({'base': 'paper_straight', 'axes': {
        'psi0_deg': [0.0, 90.0, 180.0], 'model_variant': ['literal', 'consistent']}})
    assert len(runs) == 6 and opts['time_limit'] is None
    assert runs[1] == {'psi0_deg': 0.0, 'model_variant': 'consistent'}
    spec = {'base': 'paper_straight', 'sampling': 'random', 'samples': 5, 'seed': 7,
            'axes': {'current_speed': {'uniform': [0.0, 0.5]},
                     'path_type': ['straight', 'hermite']}}
    a, b = expand_spec(spec)[1], expand_spec(spec)[1]
    assert a == b and len(a) == 5
    assert all(0.0 <= r['current_speed'] < 0.5 for r in a)


@pytest.mark.parametrize('spec, match', [
    ({'base': 'paper_straight', 'axes': {'wind': [1.0]}}, 'unknown axis'),
    ({'base': 'paper_straight', 'axes': {'psi0_deg': ['north']}}, 'not a finite number'),
    ({'base': 'paper_straight', 'axes': {'psi0_deg': [math.nan]}}, 'not a finite number'),
    ({'base': 'paper_straight', 'axes': {'psi0_deg': []}}, 'at least one value'),
    ({'base': 'paper_straight', 'sampling': 'random', 'seed': 1, 'axes': {}}, 'samples'),
    ({'base': 'paper_straight', 'axes': {'current_speed': {'uniform': [0.0, 1.0]}}},
     'random sample only'),
    ({'base': 'no_such_scenario'}, 'not found'),
    ({'base': 'paper_straight', 'time_limit': -1.0}, 'time_limit'),
    ({'base': 'paper_straight', 'speed': 1}, 'unknown key'),
])
def test_bad_specs_are_refused(spec, match):
    with pytest.raises(SpecError, match=match):
        expand_spec(spec)


def test_bad_value_is_refused_with_one_line_and_exit_2(tmp_path, capsys):
    spec = tmp_path / 'bad.yaml'
    spec.write_text('base: paper_straight\naxes:\n  current_speed: [0.1, -0.5]\n')
    assert main([str(spec), '--out', str(tmp_path / 'out')]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert 'current_speed' in err and '-0.5' in err
    assert not (tmp_path / 'out').exists()


def _series(t, psi, leg, theta, complete, kind=''):
    n = len(t)
    return TimeSeries({'t': t, 'psi': psi, 'leg': leg, 'theta': theta, 'x': np.zeros(n),
                       'y': np.zeros(n)}, complete, float(t[-1]),
                      reason_kind=kind or ('completed' if complete else 'time_limit'))


def test_outcome_classes_by_hand():
    t = np.arange(0.0, 1000.0, 1.0)
    straight = np.zeros_like(t)
    one_loop = np.concatenate([np.zeros(400), np.linspace(0.0, 2.2 * math.pi, 200),
                               np.full(400, 2.2 * math.pi)])
    wrap = (one_loop + math.pi) % (2 * math.pi) - math.pi
    moving = 0.41 * t
    legs = np.zeros_like(t)
    assert heading_loops(wrap, legs) == {'0': 1}
    # The same turn spread over two legs is no loop.
    assert heading_loops(wrap, (t >= 500).astype(float)) == {'0': 0, '1': 0}
    assert classify(_series(t, straight, legs, moving, True), 0.41) == 'completed_on_path'
    assert classify(_series(t, wrap, legs, moving, True), 0.41) == 'completed_with_loops'
    spin = (0.03 * t + math.pi) % (2 * math.pi) - math.pi   # 9 deg/s over the last 300 s
    assert classify(_series(t, spin, legs, moving, False), 0.41) == 'circling'
    # 0.03 m/s along the path is less than 10 % of 0.41 m/s.
    assert classify(_series(t, straight, legs, 0.03 * t, False), 0.41) == 'no_progress'
    assert classify(_series(t, straight, legs, moving, False), 0.41) == 'time_limit'
    bad = straight.copy()
    bad[-1] = math.nan
    assert classify(_series(t, bad, legs, moving, False), 0.41) == 'diverged'
    # Circling and no progress only for runs that reached the time limit: a run ended by the
    # checks is labelled by what ended it, whatever its heading did.
    assert classify(_series(t, spin, legs, moving, False, 'infeasible'), 0.41) == 'infeasible'
    assert classify(_series(t, spin, legs, 0.03 * t, False, 'off_path'), 0.41) == 'off_path'
    assert classify(_series(t, straight, legs, moving, False, 'diverged'), 0.41) == 'diverged'
    assert classify(_series(t, straight, legs, moving, False, 'unknown'), 0.41) == 'unknown'


def test_every_reason_kind_has_its_outcomes_in_one_table():
    assert list(OUTCOMES_OF) == list(REASON_KINDS)
    assert OUTCOMES == ('completed_on_path', 'completed_with_loops', 'off_path', 'infeasible',
                        'circling', 'no_progress', 'time_limit', 'diverged', 'unknown')
    assert [KIND_OF[o] for o in OUTCOMES] == ['completed', 'completed', 'off_path',
                                              'infeasible', 'time_limit', 'time_limit',
                                              'time_limit', 'diverged', 'unknown']


def test_max_runs_refuses_a_large_grid_with_its_count_before_building_it():
    axes = {'x0': [float(v) for v in range(1000)], 'y0': [float(v) for v in range(1000)],
            'psi0_deg': [float(v) for v in range(100)]}     # 10^8 runs
    with pytest.raises(SpecError, match='gives 100000000 runs, more than max_runs = 5000'):
        expand_spec({'base': 'paper_straight', 'axes': axes})
    with pytest.raises(SpecError, match='gives 10000000000 runs'):
        expand_spec({'base': 'paper_straight', 'max_runs': 1_000_000,
                     'axes': {**axes, 'y0': [float(v) for v in range(100_000)]}})
    with pytest.raises(SpecError, match='max_runs'):
        expand_spec({'base': 'paper_straight', 'max_runs': 0, 'axes': {}})
    with pytest.raises(SpecError, match='gives 6000 runs'):
        expand_spec({'base': 'paper_straight', 'sampling': 'random', 'samples': 6000,
                     'seed': 1, 'axes': {'x0': {'uniform': [0.0, 1.0]}}})


def test_a_large_spec_is_validated_once_per_axis_value():
    from ship_lab.campaign import plan_chunks
    base, runs, opts = expand_spec({'base': 'paper_straight', 'max_runs': 20_000, 'axes': {
        'x0': [float(v) for v in range(100)], 'y0': [float(v) for v in range(100)],
        'guidance_law': ['los', 'vector_field']}})
    assert len(runs) == 20_000
    chunks = plan_chunks(base, runs, None, None, workers=2)
    assert sorted(i for c in chunks for i, _ in c) == list(range(20_000))
    assert max(len(c) for c in chunks) <= 2048
    bad = runs + [{'x0': 1.0, 'y0': 2e9, 'guidance_law': 'los'}]
    with pytest.raises(SpecError, match='run 20000 .*y0'):
        plan_chunks(base, bad, None, None, workers=2)


def _check_outputs(out, n_runs):
    table = pq.read_table(os.path.join(out, 'runs.parquet')).to_pylist()
    assert [r['run'] for r in table] == list(range(n_runs))
    assert all(r['outcome'] in OUTCOMES for r in table)
    assert sorted((r['psi0_deg'], r['current_speed'], r['guidance_law']) for r in table) == [
        (a, c, law) for a in (26.0, 150.0) for c in (0.0, 0.4) for law in ('los', 'vector_field')]
    # 80 s is too short for any run to complete: each was still on its way.
    assert all(r['samples'] == 801 and not r['complete'] for r in table)
    assert all(r['reason_kind'] == 'time_limit' for r in table)
    assert all(r['reason'] == 'sim-time limit 80 s reached before completion' for r in table)
    assert all(math.isfinite(r['cte_rms_m']) for r in table)
    # No completion time, never a number: null, with why in the row.
    assert all(r['time_to_complete_s'] is None for r in table)
    assert all('time_to_complete_s: the mission did not complete (sim-time limit 80 s'
               in r['missing'] for r in table)
    for png in ('failure_map.png', 'kpis_per_law.png'):
        assert os.path.getsize(os.path.join(out, png)) > 10_000
    return table


def test_campaign_on_a_local_cluster(tmp_path, capsys):
    spec = tmp_path / 'tiny.yaml'
    spec.write_text(TINY)
    out = str(tmp_path / 'out')
    # The numpy fleet: the cluster's mechanics are under test here; the compiled engine's rows
    # are checked against numpy's below (a JAX import and load per worker: 2-3 s of CPU).
    assert main([str(spec), '--out', out, '--workers', '1', '--quiet',
                 '--engine', 'numpy']) == 0
    _check_outputs(out, 8)
    assert 'steps/s' in capsys.readouterr().out


#: A base whose runs end in every way a fleet run can end: a ship started at 5 m/s, its plant
#: integrated with 1 s RK4 steps (control period 1 s: few steps, a fast test), two legs north
#: from waypoint (10, 5) to (70, 5), feasibility judged at 50 + 20 s, a 75 s time limit.
EVERY_END_BASE = """mission:
  ros__parameters:
    time_limit: 75.0
    control_period: 1.0
ship_sim:
  ros__parameters:
    model_variant: mmg
    control_period: 1.0
    integration_step: 1.0
    u0: 5.0
    desired_speed: 5.0
waypoint_manager:
  ros__parameters:
    waypoints_ned: [10.0, 5.0, 40.0, 5.0, 70.0, 5.0]
"""
#: (x0, current speed, direction toward) -> outcome, in the grid's order.
EVERY_END = [
    # Calm water: the 70 m are made good in 30 s, whatever the (null) current's direction.
    ((0.0, 0.0, 0.0), 'completed_on_path'), ((0.0, 0.0, 60.0), 'completed_on_path'),
    ((0.0, 0.0, 180.0), 'completed_on_path'),
    # A following 3 m/s current: the 1 s RK4 steps are too long for the plant (NaN at 9 s).
    ((0.0, 3.0, 0.0), 'diverged'),
    # Across the legs: swept past waypoint 2 23 m off the path at 9 s, before any verdict.
    ((0.0, 3.0, 60.0), 'off_path'),
    # Against the legs: the verdict, confirmed at 70 s.
    ((0.0, 3.0, 180.0), 'infeasible'),
    # 1070 m from the last waypoint: more than 75 s at any speed the ship makes (<= 5 m/s).
    ((-1000.0, 0.0, 0.0), 'time_limit'), ((-1000.0, 0.0, 60.0), 'time_limit'),
    ((-1000.0, 0.0, 180.0), 'time_limit'),
    ((-1000.0, 3.0, 0.0), 'diverged'),
    # Across and far: the cross-current verdict comes first.
    ((-1000.0, 3.0, 60.0), 'infeasible'), ((-1000.0, 3.0, 180.0), 'infeasible'),
]


def test_a_campaign_maps_every_way_a_run_ends(tmp_path, capsys):
    base = tmp_path / 'every_end.yaml'
    base.write_text(EVERY_END_BASE)
    spec = tmp_path / 'every_end_campaign.yaml'
    spec.write_text('base: %s\ntime_limit: 75.0\naxes:\n  x0: [0.0, -1000.0]\n'
                    '  current_speed: [0.0, 3.0]\n  current_direction_deg: [0.0, 60.0, 180.0]\n'
                    % base)
    out = tmp_path / 'out'
    assert main([str(spec), '--out', str(out), '--workers', '1', '--no-progress',
                 '--engine', 'numpy']) == 0
    printed = capsys.readouterr().out
    table = pq.read_table(out / 'runs.parquet').to_pylist()
    assert [((r['x0'], r['current_speed'], r['current_direction_deg']), r['outcome'])
            for r in table] == EVERY_END
    assert all(r['reason_kind'] == KIND_OF[r['outcome']] for r in table)
    assert all(r['complete'] == (r['outcome'] == 'completed_on_path') for r in table)
    # The summary counts every outcome, those present and the others (0).
    line = next(x for x in printed.splitlines() if x.startswith('| vector_field |'))
    header = next(x for x in printed.splitlines() if x.startswith('| law |'))
    counts = dict(zip(header.strip('| ').split(' | ')[1:], line.strip('| ').split(' | ')[1:]))
    want = {o: sum(1 for _, got in EVERY_END if got == o) for o in OUTCOMES}
    assert counts == {o: str(n) for o, n in want.items()}
    for png in ('failure_map.png', 'kpis_per_law.png'):
        assert os.path.getsize(out / png) > 10_000
    assert 'wrote %s (runs.parquet, failure_map.png, kpis_per_law.png)' % out in printed


def _row_of(outcome, law, i):
    complete = outcome.startswith('completed')
    return {'run': i, 'guidance_law': law, 'outcome': outcome, 'complete': complete,
            'current_speed': 0.1 * (i % 4), 'current_direction_deg': 45.0 * i,
            'cte_rms_after_approach_m': 1.0 + i if complete else None,
            'cte_max_m': float('nan') if outcome == 'diverged' else 2.0 + i,
            'time_to_complete_s': 100.0 + i if complete else None,
            'rudder_rate_mean_abs_deg_s': 0.5}


def test_every_figure_and_table_takes_every_outcome_and_an_unknown_one(tmp_path):
    assert set(OUTCOME_COLOURS) == set(OUTCOMES)
    kinds = list(OUTCOMES) + ['from_a_newer_worker']
    rows = [_row_of(o, law, i) for i, (o, law) in enumerate(
        (o, law) for o in kinds for law in ('los', 'vector_field'))]
    plot_failure_map(rows, str(tmp_path / 'map.png'))
    plot_kpis(rows, str(tmp_path / 'kpis.png'))
    assert os.path.getsize(tmp_path / 'map.png') > 10_000
    assert os.path.getsize(tmp_path / 'kpis.png') > 10_000
    lines = summary(rows).splitlines()
    assert lines[0] == '| law | ' + ' | '.join(kinds) + ' |'
    assert lines[2:] == ['| los | ' + ' | '.join(['1'] * len(kinds)) + ' |',
                         '| vector_field | ' + ' | '.join(['1'] * len(kinds)) + ' |']
    # Only completed runs of one law: the other law's box plots are empty, not an error.
    plot_kpis([_row_of('off_path', 'los', 0), _row_of('completed_on_path', 'ilos', 1)],
              str(tmp_path / 'kpis_one.png'))


def _free_port():
    with socket.socket() as s:
        s.bind(('127.0.0.1', 0))
        return s.getsockname()[1]


def _dask():
    exe = shutil.which('dask')
    return [exe] if exe else [sys.executable, '-m', 'dask']


def _wait_for_port(port, proc, timeout=60.0):
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            raise RuntimeError('dask scheduler exited with %s' % proc.returncode)
        with socket.socket() as s:
            if s.connect_ex(('127.0.0.1', port)) == 0:
                return
        time.sleep(0.2)
    raise RuntimeError('dask scheduler did not listen on %d' % port)


def test_campaign_on_an_external_cluster(tmp_path):
    port = _free_port()
    address = 'tcp://127.0.0.1:%d' % port
    log = open(tmp_path / 'dask.log', 'w')
    # The scheduler unpickles the tasks and the worker runs them: both import what we import.
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
    procs = []
    try:
        procs.append(subprocess.Popen(
            _dask() + ['scheduler', '--host', '127.0.0.1', '--port', str(port),
                       '--no-dashboard'], stdout=log, stderr=subprocess.STDOUT, env=env))
        _wait_for_port(port, procs[0])
        procs.append(subprocess.Popen(
            _dask() + ['worker', address, '--nworkers', '1', '--nthreads', '1',
                       '--host', '127.0.0.1', '--no-dashboard'],
            stdout=log, stderr=subprocess.STDOUT, env=env))
        spec = tmp_path / 'tiny.yaml'
        spec.write_text(TINY)
        out = str(tmp_path / 'out')
        assert main([str(spec), '--scheduler', address, '--out', out, '--quiet',
                     '--engine', 'numpy']) == 0
        _check_outputs(out, 8)
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in reversed(procs):
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
        log.close()


def test_the_compiled_and_the_numpy_fleet_give_the_same_rows():
    from ship_lab.campaign import pick_engine, run_chunk
    from ship_mission.compiled_fleet import available
    assert pick_engine('numpy') == ('numpy', '')
    with pytest.raises(SpecError, match='engine must be one of'):
        pick_engine('fortran')
    if not available():
        engine, notice = pick_engine('auto')
        assert engine == 'numpy' and 'jax is not installed' in notice
        pytest.skip('jax is not installed: only the fallback is checked')
    assert pick_engine('auto') == ('compiled', '')
    runs = list(enumerate([{'psi0_deg': 26.0, 'current_speed': 0.0},
                           {'psi0_deg': 150.0, 'current_speed': 0.4},
                           {'psi0_deg': 60.0, 'current_speed': 0.6,
                            'current_direction_deg': 180.0}]))
    compiled, _ = run_chunk('paper_straight', runs, 100.0, 'compiled')
    numpy_rows, _ = run_chunk('paper_straight', runs, 100.0, 'numpy')
    for a, b in zip(compiled, numpy_rows):
        assert a.keys() == b.keys()
        for key, value in a.items():
            if isinstance(value, float) and math.isfinite(value):
                assert abs(value - b[key]) <= 1e-9, key
            else:
                assert value == b[key] or (value != value and b[key] != b[key]), key


def test_a_campaign_reports_progress_per_run_not_per_chunk(tmp_path, capsys):
    # 24 runs in calm water, started 0, 10, ..., 230 m behind the first waypoint at 5 m/s:
    # each ends 2 s (two control steps) after the one before, so no two end on one step; in
    # 3 chunks of 8 (dealt out in turn), on the numpy fleet.
    base = tmp_path / 'every_end.yaml'
    base.write_text(EVERY_END_BASE)
    spec = tmp_path / 'progress.yaml'
    spec.write_text('base: %s\ntime_limit: 75.0\nchunk_size: 8\naxes:\n  x0: [%s]\n'
                    % (base, ', '.join('%.1f' % (-10.0 * i) for i in range(24))))
    assert main([str(spec), '--out', str(tmp_path / 'out'), '--workers', '1',
                 '--engine', 'numpy']) == 0
    err = capsys.readouterr().err
    counts = [int(m) for m in re.findall(r'campaign: (\d+)/24 runs', err)]
    assert counts == sorted(counts) and counts[-1] == 24
    assert len(set(counts)) >= 8, err
    assert 'left' in err
