"""Unit tests of the paths: switching rules, Hermite spline, projection, validation."""

import math

import numpy as np
import pytest

from ship_common.params import ParameterError
from waypoint_manager.path import (batch_path_state, PAPER_WAYPOINTS, HermitePath, PathParams,
                                   PathState, StraightPath, check_waypoints, make_path,
                                   pchip_slopes, sample_step_within)

L_SHAPE = np.array([[0.0, 0.0], [100.0, 0.0], [100.0, 100.0]])


def test_straight_projection_on_first_leg():
    path = StraightPath(L_SHAPE, 5.0)
    ref, st = path.query(50.0, 2.0, PathState())
    assert (ref.x_p, ref.y_p, ref.gamma_p, ref.leg) == (50.0, 0.0, 0.0, 0)
    assert ref.progress == pytest.approx(0.25)
    assert not ref.complete and ref.switched == ''
    assert st.leg == 0


def test_circle_of_acceptance_switches():
    path = StraightPath(L_SHAPE, 5.0)
    # 3.16 m from the leg's end (100, 0): inside R = 5.
    ref, st = path.query(97.0, 1.0, PathState())
    assert ref.switched == 'circle' and st.leg == 1
    assert ref.gamma_p == pytest.approx(math.pi / 2)        # leg 2 points east
    assert (ref.x_p, ref.y_p) == pytest.approx((100.0, 1.0))


def test_passed_the_end_switches_a_ship_that_missed_the_circle():
    path = StraightPath(L_SHAPE, 5.0)
    # 10.4 m from (100, 0), outside the circle, but 3 m past the end of leg 1.
    ref, st = path.query(103.0, -10.0, PathState())
    assert ref.switched == 'passed' and st.leg == 1


def test_no_switch_just_before_the_circle():
    path = StraightPath(L_SHAPE, 5.0)
    ref, st = path.query(94.0, 0.0, PathState())
    assert ref.switched == '' and st.leg == 0


def test_end_of_path_completes_and_latches():
    path = StraightPath(L_SHAPE, 5.0)
    ref, st = path.query(99.0, 98.0, PathState(leg=1))
    assert ref.complete and ref.switched == 'circle' and ref.progress == 1.0
    ref2, _ = path.query(0.0, 0.0, st)
    assert ref2.complete


@pytest.mark.parametrize('wps, match', [
    ([[0.0, 0.0]], 'at least two waypoints'),
    ([[0.0, 0.0], [float('nan'), 1.0]], 'finite'),
    ([[0.0, 0.0], [50.0, 0.0], [50.0, 0.0]], 'waypoints 2 and 3 are equal'),
    ([[0.0, 0.0], [50.0, 0.0], [0.0, 0.0]], 'must be open'),
    ([[0.0, 0.0], [3.0, 0.0], [100.0, 0.0]],
     r'leg 1 \(waypoint 1 to 2\) is 3 m long, shorter than the circle of acceptance R = 6.5 m'),
])
def test_bad_waypoint_lists_are_refused(wps, match):
    with pytest.raises(ParameterError, match=match):
        check_waypoints(np.array(wps, dtype=float), 6.5)


def test_odd_flat_list_refused():
    with pytest.raises(ParameterError, match='odd number'):
        PathParams(waypoints_ned=(0.0, 0.0, 10.0, 0.0, 20.0))


def test_hermite_passes_through_waypoints_with_continuous_tangent():
    wps = np.array(PAPER_WAYPOINTS)
    path = HermitePath(wps)
    assert np.allclose(path.point(path.knots), wps, atol=1e-9)
    for k in path.knots[1:-1]:
        left = path.derivative(k - 1e-7)
        right = path.derivative(k + 1e-7)
        assert np.allclose(left, right, atol=1e-5)
        assert np.hypot(*left) > 0.1
    # gamma_p (eq. 2) is continuous along the path: no jump above 2 deg per 0.1 m.
    th = np.arange(0.0, path.length, 0.1)
    d = path.derivative(th)
    gam = np.unwrap(np.arctan2(d[:, 1], d[:, 0]))
    assert np.max(np.abs(np.diff(gam))) < math.radians(2.0)


def test_pchip_slopes_by_hand():
    # Equal spacing, data 0, 1, 3: interior slope = harmonic mean of 1 and 2 = 4/3.
    m = pchip_slopes(np.array([1.0, 1.0]), np.array([0.0, 1.0, 3.0]))
    assert m[1] == pytest.approx(4.0 / 3.0)
    # Local extremum: slope zero (shape preserving).
    m = pchip_slopes(np.array([1.0, 1.0]), np.array([0.0, 1.0, 0.0]))
    assert m[1] == 0.0


@pytest.mark.parametrize('wps', [PAPER_WAYPOINTS, ((10.0, 5.0), (40.0, 5.0), (70.0, 5.0)),
                                 ((0.0, 0.0), (50.0, 0.0), (50.0, 20.0), (0.0, 20.0)),
                                 ((0.0, 0.0), (10.0, 30.0), (15.0, -5.0), (40.0, 40.0))])
def test_pchip_slopes_are_scipys_to_rounding(wps):
    interpolate = pytest.importorskip('scipy.interpolate')
    wps = np.array(wps)
    chord = np.hypot(*np.diff(wps, axis=0).T)
    knots = np.concatenate(([0.0], np.cumsum(chord)))
    ours = np.column_stack([pchip_slopes(chord, wps[:, i]) for i in range(2)])
    theirs = interpolate.PchipInterpolator(knots, wps, axis=0).derivative()(knots)
    assert np.max(np.abs(ours - theirs)) <= 1e-12


def test_the_off_path_sentence_is_the_querys():
    for path in (StraightPath(np.array(PAPER_WAYPOINTS), 6.5),
                 HermitePath(np.array(PAPER_WAYPOINTS))):
        state = batch_path_state(1)._replace(leg=np.array([path_legs(path) - 1]),
                                             theta=np.array([path.length - 1.0]))
        x, y = 445.0, 60.0       # past the last waypoint, 42 m east of it
        ref, _ = path.query(x, y, PathState(leg=path_legs(path) - 1, theta=path.length - 1.0))
        assert ref.failure == path.off_path_reason(path_legs(path) - 1, x, y)
        assert ref.failure == 'passed waypoint 7 at 42 m off the path'
        assert bool(path.query(np.array([x]), np.array([y]), state)[0].failure[0])


def path_legs(path):
    return getattr(path, 'n_legs', None) or path.n_seg


def test_hermite_cusp_gets_a_chord_tangent():
    # Both coordinates have extrema at the middle knots: PCHIP would give p' = 0 there.
    wps = np.array([[0.0, 0.0], [50.0, 0.0], [50.0, 20.0], [0.0, 20.0]])
    path = HermitePath(wps)
    for k in path.knots:
        assert np.hypot(*path.derivative(k)) > 0.1


def test_projection_stays_on_its_branch_of_a_hairpin():
    # A hairpin: the way back runs 20 m from the way out. A ship 12 m off the outbound leg is
    # closer to the return leg, but theta* must stay on the outbound branch and grow smoothly.
    wps = np.array([[0.0, 0.0], [60.0, 0.0], [60.0, 20.0], [0.0, 20.0]])
    path = HermitePath(wps, search_window=20.0)
    st = PathState()
    thetas = []
    for north in np.arange(0.0, 40.0, 0.2):
        ref, st = path.query(float(north), 12.0, st)
        thetas.append(ref.theta)
        assert ref.theta < 62.0, 'theta* jumped to the return branch'
        assert not ref.complete
    steps = np.diff(thetas)
    assert np.all(steps >= -1e-9)            # never goes back while the ship goes forward
    assert np.max(steps) < 0.5               # no jumps: the ship moves 0.2 m per query
    # The ship really going back brings theta* back.
    for north in np.arange(40.0, 20.0, -0.2):
        ref, st = path.query(float(north), 1.0, st)
    assert ref.x_p == pytest.approx(20.2, abs=0.5) and abs(ref.y_p) < 1.0


def test_projection_is_the_foot_of_the_normal():
    path = HermitePath(np.array(PAPER_WAYPOINTS))
    st = PathState()
    for north in np.arange(40.0, 300.0, 1.0):
        ref, st = path.query(float(north), 20.0, st)
    # eq. (5): the ship lies on the normal line through (x_p, y_p).
    tangent = path.derivative(ref.theta)
    assert (299.0 - ref.x_p) * tangent[0] + (20.0 - ref.y_p) * tangent[1] == pytest.approx(
        0.0, abs=1e-6)


def test_hermite_completes_at_the_last_circle():
    path = make_path(PathParams(path_type='hermite'))
    ref, st = path.query(437.0, 18.5, PathState(theta=path.length - 4.0, leg=5))
    assert ref.complete and ref.switched == 'circle'


def test_user_tangents_are_used():
    wps = np.array([[0.0, 0.0], [100.0, 0.0]])
    path = HermitePath(wps, tangents=np.array([[0.0, 1.0], [0.0, 1.0]]))
    assert path.gamma(0.0) == pytest.approx(math.pi / 2)
    with pytest.raises(ParameterError, match='one \\(north, east\\) pair per waypoint'):
        PathParams(path_type='hermite', tangents_ned=(1.0, 0.0))


@pytest.mark.parametrize('path_type', ['straight', 'hermite'])
def test_query_on_arrays_equals_query_per_ship(path_type):
    path = make_path(PathParams(path_type=path_type))
    rng = np.random.default_rng(3)
    n = 200
    x = rng.uniform(20.0, 460.0, n)
    y = rng.uniform(-10.0, 50.0, n)
    legs = rng.integers(0, 6, n)
    thetas = path.length * legs / 6.0
    done = rng.random(n) < 0.1
    state = PathState(legs, thetas, done)
    assert batch_path_state(n).leg.shape == (n,)
    ref, new = path.query(x, y, state)
    for i in range(n):
        r, s = path.query(float(x[i]), float(y[i]),
                          PathState(int(legs[i]), float(thetas[i]), bool(done[i])))
        assert (ref.leg[i], ref.complete[i], new.leg[i]) == (r.leg, r.complete, s.leg)
        for f in ('x_p', 'y_p', 'gamma_p', 'theta', 'progress'):
            assert getattr(ref, f)[i] == pytest.approx(getattr(r, f), abs=1e-12)


def test_sample_step_within_keeps_a_fitting_step_and_coarsens_one_that_does_not():
    assert sample_step_within(1500.0, 7, 0.5, 20000) == 0.5           # 3,000 points: fits
    # 0.0001 m on 1500 m (15 million points) and a 1e7 m leg at 0.5 m: coarsened to fit
    assert sample_step_within(1500.0, 7, 1e-4, 20000) == pytest.approx(1500.0 / 19991)
    step = sample_step_within(1e7, 2, 0.5, 20000)
    path = StraightPath(np.array([[0.0, 0.0], [1e7, 0.0]]), 6.5)
    assert len(path.sample(step)) <= 20000
    # more waypoints than points: the coarsest step (the whole length)
    assert sample_step_within(100.0, 50, 0.5, 40) == 100.0
