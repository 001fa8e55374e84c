"""Statistics over seeds (ship_lab.seed_stats) and compare_laws --seeds, by hand."""

import json
import math

import pytest

from ship_lab.compare_laws import main
from ship_lab.seed_stats import holm, interval, paired, pairwise
from ship_mission.metrics import rudder_reversals


def test_interval_is_the_student_t_interval():
    iv = interval([1.0, 2.0, 3.0, None])
    # t_{0.975, 2} = 4.302653, s = 1: half-width 4.302653 / sqrt(3).
    assert (iv.n, iv.mean, iv.std) == (3, 2.0, 1.0)
    assert iv.hi - 2.0 == pytest.approx(4.302653 / math.sqrt(3), rel=1e-6)
    assert interval([5.0]).lo is None and interval([]).mean is None


def test_paired_differences_and_holm():
    a = [1.0, 2.0, 3.0, 4.0]
    t = paired('a', a, 'b', [x + 0.5 for x in a])
    assert t.deterministic and t.significant and t.diff.mean == -0.5 and t.p is None
    same = paired('a', a, 'c', a)
    assert same.deterministic and not same.significant
    noisy = paired('a', [1.0, 2.0, 3.0, 4.0], 'd', [1.1, 1.8, 3.3, 3.9])
    # d = (-0.1, 0.2, -0.3, 0.1): mean -0.025, s = 0.22174, t = -0.2255 on 3 degrees of
    # freedom: two-sided p = 0.836.
    assert noisy.p == pytest.approx(0.836, abs=1e-3) and not noisy.significant
    # Holm: sorted p 0.01, 0.02, 0.04 of three tests -> 0.03, 0.04, 0.04.
    from ship_lab.seed_stats import Paired
    ps = [Paired('x', 'y', interval([1, 2]), p) for p in (0.04, 0.01, 0.02)]
    assert [t.p_holm for t in holm(ps)] == pytest.approx([0.04, 0.03, 0.04])
    assert len(pairwise({'a': a, 'b': a, 'c': a})) == 3


def test_reversals_count_direction_changes_beyond_the_band():
    deg = math.radians
    assert rudder_reversals([deg(v) for v in (0, 1, 2, 1, 0, 1, 2)]) == 2
    assert rudder_reversals([deg(v) for v in (0, 0.05, 0, 0.05, 0)]) == 0


def test_compare_laws_with_seeds_prints_intervals_and_refuses_bad_seeds(tmp_path, capsys):
    out = str(tmp_path / 'o')
    assert main(['--scenarios', 'paper_straight_sea', '--laws', 'vector_field', 'los',
                 '--seeds', '3', '--set', 'mission.time_limit=40', '--out', out]) == 0
    text = capsys.readouterr().out
    assert '### paper_straight_sea: mean [95 % interval] over 3 seeds (19..21)' in text
    assert '| vector_field | 0/3 |' in text
    summary = json.load(open(tmp_path / 'o' / 'seeds.json'))
    laws = summary['scenarios']['paper_straight_sea']['laws']
    assert laws['los']['rudder_rate_mean_abs_deg_s']['n'] == 3
    rows = json.load(open(tmp_path / 'o' / 'kpi.json'))
    assert sorted({r['seed'] for r in rows}) == [19, 20, 21]
    assert main(['--set', 'ship_sim.seed=3', '--out', out]) == 2
    assert main(['--seeds', '-1', '--out', out]) == 2


def test_the_summary_does_not_depend_on_the_number_of_processes(tmp_path):
    out = {}
    for jobs in (1, 2):
        d = str(tmp_path / str(jobs))
        assert main(['--scenarios', 'paper_straight_sea', '--laws', 'vector_field', 'nelson',
                     '--seeds', '2', '--workers', str(jobs), '--set', 'mission.time_limit=20',
                     '--out', d]) == 0
        out[jobs] = json.load(open(tmp_path / str(jobs) / 'seeds.json'))
    assert out[1] == out[2]
