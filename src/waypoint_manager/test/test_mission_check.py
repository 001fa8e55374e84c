"""Current observer, feasibility formula, heading loops and the leg-end rule: hand values."""

import math

import numpy as np
import pytest

from ship_common.params import ParameterError
from waypoint_manager.current_observer import (ObserverParams, ObserverState, observe_current,
                                               velocity_over_ground_ned)
from waypoint_manager.mission_check import (along_track_speed, CheckParams, CheckState,
                                            count_heading_loops, heading_loops, judge_leg,
                                            leg_directions, LoopState, mission_check)
from waypoint_manager.path import HermitePath, leg_end_rule, PathState, StraightPath

OP = ObserverParams(current_time_constant=10.0, assumed_speed_through_water=0.41)


def run_observer(vc_n, vc_e, psi, u_r, seconds, dt=0.1, u_water='measured'):
    """A ship heading psi at u_r through the water in a constant current: over ground."""
    # Body velocity over ground = u_r + current in body axes (the plant's over_ground).
    c, s = math.cos(psi), math.sin(psi)
    u = u_r + vc_n * c + vc_e * s
    v = -vc_n * s + vc_e * c
    st = ObserverState()
    for k in range(int(round(seconds / dt)) + 1):
        st = observe_current(st, k * dt, u, v, psi, u_r if u_water == 'measured' else None, OP)
    return st


def test_body_to_ned_rotation():
    # Heading east (90 deg): surge is east, sway to starboard is south.
    assert velocity_over_ground_ned(1.0, 0.5, math.pi / 2) == pytest.approx((-0.5, 1.0))


def test_observer_starts_at_zero_and_converges_with_its_time_constant():
    st = run_observer(-0.4, 0.0, math.radians(20.0), 0.41, 0.0)
    assert (st.v_n, st.v_e, st.u_w) == (0.0, 0.0, 0.41)
    # After one time constant the error is exp(-1) of the current (exact discretisation).
    st = run_observer(-0.4, 0.0, math.radians(20.0), 0.41, 10.0)
    assert st.v_n == pytest.approx(-0.4 * (1.0 - math.exp(-1.0)), rel=1e-9)
    assert st.v_e == pytest.approx(0.0, abs=1e-12)
    st = run_observer(0.3, -0.2, 1.0, 0.41, 50.0)
    assert st.age() == pytest.approx(50.0)
    assert math.hypot(st.v_n - 0.3, st.v_e + 0.2) == pytest.approx(
        math.hypot(0.3, 0.2) * math.exp(-5.0), rel=1e-9)


def test_observer_without_a_log_assumes_the_speed_and_is_biased_by_the_difference():
    # The ship makes 0.35 m/s through the water, the observer assumes 0.41 m/s: heading north,
    # the estimate is 0.06 m/s too far south.
    st = run_observer(0.1, 0.0, 0.0, 0.35, 200.0, u_water=None)
    assert st.v_n == pytest.approx(0.1 - 0.06, abs=1e-8)
    assert st.speed() == pytest.approx(0.04, abs=1e-8)
    assert st.direction() == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize('u, vn, ve, gamma, expected', [
    (0.41, 0.0, 0.0, 0.3, 0.41),                       # no current: U
    (0.41, -0.4, 0.0, 0.0, 0.01),                      # head current: U - V_c
    (0.41, 0.4, 0.0, 0.0, 0.81),                       # following current: U + V_c
    (0.5, 0.0, 0.3, 0.0, 0.4),                         # across: sqrt(0.25 - 0.09)
    (0.41, 0.0, 0.5, 0.0, float('nan')),               # across, stronger than the ship
    # strong_current (0.6 m/s toward 45 deg) on a north leg: 0.6 sin 45 = 0.424 > 0.41
    (0.41, 0.6 / math.sqrt(2), 0.6 / math.sqrt(2), 0.0, float('nan')),
    # ... and on the paper's leg 1 (gamma_p = atan(5 / 80) = 3.58 deg, a = 41.42 deg):
    # 0.6 cos a + sqrt(0.41^2 - (0.6 sin a)^2) = 0.4500 + 0.1024
    (0.41, 0.6 / math.sqrt(2), 0.6 / math.sqrt(2), math.atan2(5.0, 80.0), 0.5524),
])
def test_along_track_speed_velocity_triangle(u, vn, ve, gamma, expected):
    speed, along, cross = along_track_speed(u, vn, ve, gamma)
    if math.isnan(expected):
        assert math.isnan(speed)
    else:
        assert speed == pytest.approx(expected, abs=1e-4)
    # a = beta_c - gamma_p: the components are V_c cos a and V_c sin a
    vc, beta = math.hypot(vn, ve), math.atan2(ve, vn)
    assert along == pytest.approx(vc * math.cos(beta - gamma), abs=1e-12)
    assert cross == pytest.approx(vc * math.sin(beta - gamma), abs=1e-12)


def test_judge_leg_thresholds():
    p = CheckParams(min_progress_speed=0.05, slow_progress_speed=0.2)
    assert judge_leg(0, 0.0, 0.41, -0.4, 0.0, p).verdict == 'infeasible'    # 0.01 m/s
    assert judge_leg(0, 0.0, 0.41, -0.3, 0.0, p).verdict == 'slow'          # 0.11 m/s
    assert judge_leg(0, 0.0, 0.41, -0.04, 0.0, p).verdict == 'ok'           # 0.37 m/s
    j = judge_leg(2, 0.0, 0.41, 0.0, 0.5, p)                                 # imaginary
    assert j.verdict == 'infeasible'
    text = j.describe(0.5, math.pi / 2, 0.05)
    assert 'leg 3 (0 deg): cross-current 0.50 m/s exceeds' in text
    with pytest.raises(ParameterError, match='slow_progress_speed'):
        CheckParams(min_progress_speed=0.3, slow_progress_speed=0.2)


def test_mission_check_waits_for_the_estimate_then_judges_the_remaining_legs():
    cp = CheckParams(feasibility_settle_time=50.0)
    gammas = leg_directions(np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]]))
    assert gammas == pytest.approx((0.0, math.pi / 2))
    st = CheckState()
    # Current 0.4 m/s toward east, the ship heading north at 0.41 through the water.
    for k in range(601):
        rep, st = mission_check(st, k * 0.1, 0, 0.41, 0.4, 0.0, 0.41, gammas, OP, cp)
        if k * 0.1 < 50.0 - 1e-9:
            assert rep.verdict == 'settling'
    # Leg 1 (north) has 0.4 m/s across: sqrt(0.41^2 - 0.4^2) = 0.09 m/s, slow; leg 2 (east)
    # 0.81 m/s. The worst remaining leg is reported.
    assert rep.verdict == 'slow' and rep.leg.leg == 0
    assert rep.leg.speed_along == pytest.approx(math.sqrt(0.41 ** 2 - 0.4 ** 2), abs=0.01)
    rep, st = mission_check(st, 60.1, 1, 0.41, 0.4, 0.0, 0.41, gammas, OP, cp)
    assert rep.verdict == 'ok' and rep.leg.leg == 1


def test_heading_loops_count_full_turns_on_one_leg():
    st = LoopState()
    for k in range(75):                       # 0 .. 370 deg in 5 deg steps, clockwise
        st = count_heading_loops(st, 0, math.radians(5.0 * k))
    assert (st.loops, st.leg_loops) == (1, 1)
    st = count_heading_loops(st, 1, 0.0)      # a new leg restarts the sum
    assert (st.loops, st.leg_loops, st.turned) == (1, 0, 0.0)
    # Weaving +-30 deg for a long time adds up to nothing.
    psi = np.radians(30.0 * np.sin(np.linspace(0.0, 60.0 * math.pi, 3000)))
    assert heading_loops(psi, np.zeros_like(psi)) == 0
    # Two turns counter-clockwise through the +-pi seam, NaN samples skipped.
    psi = np.concatenate([-np.radians(np.arange(0.0, 735.0, 5.0)), [np.nan]])
    assert heading_loops(psi, np.zeros_like(psi)) == 2


@pytest.mark.parametrize('dx, dy, rule, off', [
    (-3.0, 2.0, 'circle', 0.0),       # inside R = 5
    (-10.0, 2.0, '', 0.0),            # before the end line
    (1.0, 12.0, 'passed', 12.0),      # past it, 12 m off: within the 20 m bound
    (0.0, -25.0, 'off', 25.0),        # on the end line, 25 m off: not done
])
def test_leg_end_rule(dx, dy, rule, off):
    # Leg pointing north (unit tangent (1, 0)), R = 5 m, bound 20 m.
    assert leg_end_rule(dx, dy, 1.0, 0.0, 5.0, 20.0) == (rule, pytest.approx(off))


def test_straight_path_fails_when_a_waypoint_is_passed_far_off_the_path():
    wps = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0], [200.0, 100.0]])
    path = StraightPath(wps, 5.0, 20.0)
    ref, st = path.query(50.0, 0.0, PathState())
    ref, st = path.query(101.0, 10.0, st)          # past waypoint 2, 10 m off: switched
    assert (ref.leg, ref.switched, ref.failure) == (1, 'passed', '')
    ref, st = path.query(50.0, 90.0, st)            # 50 m off leg 2, before its end line
    assert ref.failure == '' and ref.leg == 1
    ref, st = path.query(40.0, 130.0, st)           # past the end line (east >= 100), 60 m off
    assert ref.failure == 'passed waypoint 3 at 60 m off the path'
    assert not ref.complete and ref.leg == 1
    # Latched: the failed leg stays the reference, nothing switches or completes any more.
    ref, st = path.query(200.0, 100.0, st)
    assert ref.failure and not ref.complete and ref.leg == 1


def test_hermite_path_fails_past_its_end_off_the_path_and_completes_near_it():
    wps = np.array([[0.0, 0.0], [50.0, 0.0], [100.0, 0.0]])
    path = HermitePath(wps, radius=5.0, bound=20.0)
    st = PathState(leg=1, theta=90.0)
    ref, st_ok = path.query(101.0, 8.0, st)          # past the end, 8 m off: complete
    assert ref.complete and ref.switched == 'passed' and not ref.failure
    ref, st_bad = path.query(101.0, -30.0, st)       # 30 m off: fails
    assert ref.failure == 'passed waypoint 3 at 30 m off the path' and not ref.complete


def _brute_worst(gammas, start, v_n, v_e):
    """The leg >= start nearest the upstream direction, by a pass over every leg."""
    from waypoint_manager.mission_check import upstream_distance
    d = [(upstream_distance(g, v_n, v_e), k) for k, g in enumerate(gammas) if k >= start]
    return min(d)[1]


def test_worst_leg_by_bisection_equals_a_pass_over_every_leg():
    rng = np.random.default_rng(7)
    wps = np.cumsum(rng.uniform(-50.0, 50.0, (400, 2)), axis=0)
    gammas = leg_directions(wps)
    for _ in range(300):
        start = int(rng.integers(0, len(gammas)))
        vn, ve = rng.uniform(-0.6, 0.6, 2)
        assert gammas.worst(start, vn, ve) == _brute_worst(gammas, start, vn, ve)
    # Equal directions: the first of them; the circle's seam (upstream near +-pi).
    same = leg_directions(np.array([[0.0, 0.0], [10.0, 0.0], [20.0, 0.0], [20.0, 10.0]]))
    assert same.worst(0, -0.3, 0.0) == 0 and same.worst(1, -0.3, 0.0) == 1
    assert same.worst(0, 0.0, -0.3) == 2
    seam = leg_directions(np.array([[0.0, 0.0], [-10.0, 0.1], [-20.0, 0.0], [-10.0, 0.0]]))
    assert seam.worst(0, 0.3, 0.0) == _brute_worst(seam, 0, 0.3, 0.0)


@pytest.mark.parametrize('vc, beta_deg', [(0.2, 30.0), (0.4, 180.0), (0.45, 100.0),
                                          (0.6, 250.0), (0.0, 0.0)])
def test_the_leg_nearest_upstream_is_the_slowest_or_an_infeasible_one(vc, beta_deg):
    # The module docstring's argument, on the paper's legs and a zig-zag of every direction.
    b = math.radians(beta_deg)
    vn, ve = vc * math.cos(b), vc * math.sin(b)
    for wps in (np.array([[40.0, 20.0], [120.0, 25.0], [160.0, 18.0], [200.0, 22.0],
                          [280.0, 5.0], [360.0, 20.0], [440.0, 18.0]]),
                np.cumsum([[math.cos(a), math.sin(a)] for a in np.radians(np.arange(0, 720, 7))],
                          axis=0) * 10.0):
        gammas = leg_directions(wps)
        speeds = [along_track_speed(0.41, vn, ve, g)[0] for g in gammas]
        k = gammas.worst(0, vn, ve)
        if any(not s >= 0.05 for s in speeds):
            assert not speeds[k] >= 0.05
        else:
            assert speeds[k] == pytest.approx(min(speeds), abs=1e-12)


def test_an_infeasible_verdict_is_confirmed_over_a_window_and_a_moment_is_not():
    cp = CheckParams(feasibility_settle_time=50.0, feasibility_confirm_time=20.0)
    gammas = leg_directions(np.array([[0.0, 0.0], [100.0, 0.0]]))
    st = CheckState()
    verdicts = {}
    # Current 0.4 m/s toward south against a north leg (0.01 m/s along): heading north.
    for k in range(1201):
        t = k * 0.1
        # 55-58 s: a moment in which the measurement says the current is gone.
        u = 0.41 if 55.0 <= t < 58.0 else 0.01
        rep, st = mission_check(st, t, 0, u, 0.0, 0.0, 0.41, gammas, OP, cp)
        verdicts.setdefault(rep.verdict, t)
    assert verdicts['settling'] == 0.0
    assert verdicts['suspect'] == pytest.approx(50.0)
    # 55-58 s the estimate recovers toward no current: the window restarts after it.
    assert verdicts['infeasible'] > 58.0 + 20.0 - 1e-9
    assert rep.verdict == 'infeasible' and 'suspect' not in rep.message
    assert rep.message.startswith('leg 1 (0 deg): along-track speed over ground')


def test_mission_check_on_a_hundred_thousand_legs_judges_the_worst():
    # Feasibility costs O(log legs) per check (bisection; issue 15): here the answer.
    rng = np.random.default_rng(3)
    wps = np.cumsum(rng.uniform(10.0, 20.0, (100_001, 2)) * rng.choice([-1, 1], (100_001, 2)),
                    axis=0)
    gammas = leg_directions(wps)
    cp = CheckParams(feasibility_settle_time=0.0, feasibility_confirm_time=0.0)
    st = CheckState()
    for k in range(3):
        rep, st = mission_check(st, k * 0.1, 5, 0.41, 0.0, 0.3, 0.41, gammas, OP, cp)
    assert rep.leg.leg == _brute_worst(gammas, 5, st.observer.v_n, st.observer.v_e)


def test_loop_step_on_arrays_counts_as_count_heading_loops_on_each_run():
    from waypoint_manager.mission_check import loop_step
    rng = np.random.default_rng(11)
    runs, steps = 6, 3000
    rate = rng.uniform(-0.2, 0.2, runs)           # some turn steadily, some weave
    psi = np.cumsum(rate + rng.normal(0.0, 0.3, (steps, runs)), axis=0)
    psi = (psi + math.pi) % (2 * math.pi) - math.pi
    legs = (np.arange(steps)[:, None] // rng.integers(200, 900, runs)).astype(np.int64)
    leg_prev, psi_prev = np.full(runs, -1), np.full(runs, np.nan)
    turned, loops, leg_loops = np.zeros(runs), np.zeros(runs, dtype=np.int64), np.zeros(
        runs, dtype=np.int64)
    scalar = [LoopState() for _ in range(runs)]
    for k in range(steps):
        turned, loops, leg_loops = loop_step(leg_prev, psi_prev, turned, loops, leg_loops,
                                             legs[k], psi[k])
        leg_prev, psi_prev = legs[k], psi[k]
        scalar = [count_heading_loops(st, int(legs[k, j]), float(psi[k, j]))
                  for j, st in enumerate(scalar)]
    assert [s.loops for s in scalar] == list(loops) and sum(loops) > 0
    assert [s.leg_loops for s in scalar] == list(leg_loops)
    np.testing.assert_allclose([s.turned for s in scalar], turned, rtol=0.0, atol=1e-12)


def test_heading_loops_per_leg_counts_as_count_heading_loops_sample_by_sample():
    # The numpy count (runs of one leg, cumulative sums restarted after each loop) against
    # the sample-by-sample counter on random series: drifting turns, legs met again, NaNs.
    from waypoint_manager.mission_check import (count_heading_loops, heading_loops_per_leg,
                                                LoopState)

    def by_sample(psi, leg):
        st, out = LoopState(), {}
        for p, k in zip(psi, leg):
            if math.isfinite(p) and math.isfinite(k):
                st = count_heading_loops(st, int(k), float(p))
                out[str(int(k))] = st.leg_loops
        return out

    rng = np.random.default_rng(3)
    loops = 0
    for trial in range(300):
        n = int(rng.integers(0, 400))
        psi = np.angle(np.exp(1j * np.cumsum(rng.normal(rng.uniform(-0.3, 0.3),
                                                        rng.uniform(0.01, 1.5), n))))
        leg = (rng.integers(0, 3, n) if trial % 3 == 0
               else np.sort(rng.integers(0, 5, n))).astype(float)
        if n and trial % 5 == 0:
            psi[rng.integers(0, n, 3)] = np.nan
            leg[rng.integers(0, n, 2)] = np.nan
        want = by_sample(psi, leg)
        got = heading_loops_per_leg(psi, leg)
        assert (got, list(got)) == (want, list(want))
        loops += sum(want.values())
    assert loops > 50           # the series did loop
