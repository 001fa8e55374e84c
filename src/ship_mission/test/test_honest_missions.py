"""Closed loop (in-process): the three readings of the paper's current, and the observer."""

import functools
import math

import numpy as np
import pytest

from ship_mission.closed_loop import run_batch
from ship_mission.metrics import compute_metrics
from ship_mission.suite_config import load_config
from waypoint_manager.current_observer import ObserverState, observe_current

OFF = {'waypoint_manager': {'check_feasibility': False}}


@functools.lru_cache(maxsize=None)
def batch(name):
    """Run a scenario once for the module."""
    return run_batch(load_config(name))


def test_paper_literal_current_fails_fast_and_says_why():
    ts = run_batch(load_config('paper_literal_current'))
    assert not ts.complete and ts.reason_kind == 'infeasible'
    # Judged when the estimate has settled (feasibility_settle_time = 50 s) and the verdict
    # held for feasibility_confirm_time = 20 s: 0.41 - 0.40 m/s on the leg nearest upstream
    # (leg 6, -1.4 deg, the current flows toward 180 deg).
    assert ts.end_time == pytest.approx(70.0)
    assert ts.reason.startswith('infeasible leg 6 (359 deg): along-track speed over ground')
    speed = float(ts.reason.split('ground ')[1].split(' m/s')[0])
    # 0.41 - 0.40 cos(1.4 deg) = 0.0101 m/s with the true current (the estimate's is close).
    assert speed == pytest.approx(0.010, abs=0.002)
    assert '< minimum progress 0.050 m/s' in ts.reason
    assert 'current 0.40 m/s toward 180 deg' in ts.reason


def test_paper_literal_current_without_the_check_runs_to_the_time_limit():
    ts = run_batch(load_config('paper_literal_current', OFF), time_limit=300.0)
    assert not ts.complete and ts.reason.startswith('sim-time limit')
    assert ts.reason_kind == 'time_limit'
    assert ts['x'][-1] < 40.0       # after 300 s it has not reached waypoint 1 (40 m north)


def test_paper_froude_current_completes():
    ts = batch('paper_froude_current')
    m = compute_metrics(ts)
    assert ts.complete and ts.reason == '' and ts.reason_kind == 'completed'
    assert m['time_to_complete_s'] == pytest.approx(1209.3, rel=0.1)
    assert m['cte_rms_after_approach_m'] < 1.0
    assert m['heading_loops'] == 0


def test_strong_current_is_infeasible_across_the_legs():
    ts = run_batch(load_config('strong_current'))
    assert not ts.complete and ts.end_time == pytest.approx(70.0)
    assert ts.reason_kind == 'infeasible'
    assert 'cross-current' in ts.reason and 'exceeds the speed through the water' in ts.reason


def test_strong_current_without_the_check_fails_by_the_completion_rule():
    ts = run_batch(load_config('strong_current', OFF))
    m = compute_metrics(ts)
    assert not ts.complete
    assert ts.reason == 'passed waypoint 2 at 89 m off the path'
    assert ts.reason_kind == 'off_path'
    assert ts.end_time == pytest.approx(244.0, rel=0.1)
    # It circles before it is swept past waypoint 2: counted in the metrics and the core.
    assert m['heading_loops'] == 4 == ts.meta['heading_loops']


@pytest.mark.parametrize('name', ['paper_straight', 'paper_froude_current'])
def test_observer_converges_to_the_true_current_in_the_sim(name):
    cfg = load_config(name)
    ts = batch(name)
    b = math.radians(cfg.ship.current_direction_deg)
    true = (cfg.ship.current_speed * math.cos(b), cfg.ship.current_speed * math.sin(b))
    st, err = ObserverState(), []
    for t, u, v, psi, ur in zip(ts['t'], ts['u'], ts['v'], ts['psi'], ts['u_r']):
        st = observe_current(st, t, u, v, psi, ur, cfg.observer)
        err.append(math.hypot(st.v_n - true[0], st.v_e - true[1]))
    err, t = np.array(err), ts['t']
    # The same estimate as the runner's (the waypoint manager's) own.
    assert (st.v_n, st.v_e) == ts.meta['current_estimate_ned']
    late = err[t >= 50.0]
    # Measured: paper_straight (0.4 m/s) 0.135 m/s at 10 s (exp(-1) of it is 0.147), 0.0175
    # m/s RMS after 50 s (sway through the water in the turns), 0.0006 m/s at the end;
    # paper_froude_current (0.04 m/s) 0.0047 RMS, 0.0014 at the end.
    assert np.sqrt(np.mean(late ** 2)) < 0.02
    assert late.max() < 0.06
    assert err[-1] < 0.002
    if name == 'paper_straight':
        assert err[np.searchsorted(t, 10.0)] == pytest.approx(0.135, rel=0.1)
