"""Unit tests of the vector-field law with hand-derived values."""

import math

import pytest

from ship_common.params import ParameterError
from vf_guidance.guidance import (check_theta, crab_angle, cross_track_error, guidance,
                                  GuidanceParams, initial_guidance_state, vector_field_angle)

P = GuidanceParams()  # the paper's: Delta = 6.5 m, theta = 1 + 0.4 |y_e|


def _g(x, y, u, v, gamma_p, params=P):
    """One first evaluation of the law (fresh state, dt = 0) at path origin (0, 0)."""
    out, _ = guidance(x, y, u, v, 0.0, 0.0, gamma_p, initial_guidance_state(), params, 0.0)
    return out


def test_cross_track_sign_is_positive_to_starboard():
    # Path heading north (gamma 0): a ship east of it is to starboard.
    assert cross_track_error(10.0, 3.0, 0.0, 0.0, 0.0) == pytest.approx(3.0)
    # Path heading east: a ship south of it is to starboard.
    assert cross_track_error(-2.0, 5.0, 0.0, 0.0, math.pi / 2) == pytest.approx(2.0)


@pytest.mark.parametrize('y_e, expected', [
    (6.5, math.pi / 4),          # (6.5/6.5)^3.6 = 1, atan(1) = 45 deg
    (13.0, 1.557195),            # 2^6.2 = 73.517, atan = 89.221 deg
    (-3.25, -0.200339),          # 0.5^2.3 = 0.203063, atan = 0.200339 rad
    (0.0, 0.0),
])
def test_vector_field_angle_by_hand(y_e, expected):
    th = 1.0 + 0.4 * abs(y_e)
    assert vector_field_angle(y_e, 6.5, th) == pytest.approx(expected, abs=1e-6)


def test_law_steers_back_toward_the_path():
    # Ship 6.5 m to starboard of a northbound path: desired course 45 deg to port.
    out = _g(0.0, 6.5, 0.4, 0.0, 0.0)
    assert out.y_e == pytest.approx(6.5)
    assert out.chi_d == pytest.approx(-math.pi / 4)
    assert out.theta == pytest.approx(3.6)
    out = _g(0.0, -6.5, 0.4, 0.0, 0.0)
    assert out.chi_d == pytest.approx(math.pi / 4)


def test_theta_one_is_proportional_los():
    los = GuidanceParams(theta_0=1.0, theta_gain=0.0)
    for y_e in (-20.0, -2.0, 0.3, 2.0, 20.0):
        out = _g(0.0, y_e, 0.4, 0.0, 0.3, los)
        expected = 0.3 - math.atan(out.y_e / 6.5)
        assert out.chi_d == pytest.approx(expected, abs=1e-12)


def test_crab_angle_compensation_eq_43():
    out = _g(0.0, 0.0, 0.4, 0.1, 0.2)
    assert out.beta == pytest.approx(math.atan2(0.1, 0.4))
    assert out.chi_d == pytest.approx(0.2)
    assert out.psi_d == pytest.approx(0.2 - 0.244979, abs=1e-6)
    off = _g(0.0, 0.0, 0.4, 0.1, 0.2, GuidanceParams(crab_source='none'))
    assert off.psi_d == pytest.approx(0.2)
    assert crab_angle(0.001, 0.001, min_speed=0.02) == 0.0


def test_heading_wraps_at_pi():
    # Path heading 179 deg; the ship 6.5 m east of it is to port (y_e = 6.5 cos 179 deg =
    # -6.49901 m), so chi_d = 179 deg + 44.98 deg = 223.98 deg, wrapped to -136.02 deg.
    out = _g(0.0, 6.5, 0.4, 0.0, math.radians(179.0))
    assert out.y_e == pytest.approx(-6.49901, abs=1e-5)
    assert out.chi_d == pytest.approx(-2.373922, abs=1e-5)
    assert -math.pi <= out.psi_d < math.pi


def test_huge_error_does_not_overflow():
    assert vector_field_angle(1e6, 6.5, 1.0 + 0.4e6) == pytest.approx(math.pi / 2)
    assert vector_field_angle(-1e6, 6.5, 1.0 + 0.4e6) == pytest.approx(-math.pi / 2)


def test_theta_must_satisfy_the_property():
    # C_r of eq. (33): min of |y|^(0.4 |y|) at |y| = 1/e, exp(-0.4/e) = 0.8632 (the paper's
    # 0.86); the grid (0.025 m) finds it within 1e-3.
    assert check_theta(P.theta()) == pytest.approx(math.exp(-0.4 / math.e), abs=1e-3)
    assert check_theta(GuidanceParams(theta_gain=0.0).theta()) == 1.0     # LOS: g = 1
    # theta(0) > 1: g(0) = 0, no exponential rate near the path (C_r = 0), yet allowed.
    assert check_theta(GuidanceParams(theta_0=1.5).theta()) == 0.0
    with pytest.raises(ParameterError, match='theta\\(t, 0\\) = 0.9 < 1'):
        check_theta(lambda y: 0.9 + abs(y))
    with pytest.raises(ParameterError, match='non-decreasing'):
        check_theta(lambda y: 2.0 - 0.01 * abs(y))
    with pytest.raises(ParameterError, match='theta_0: must be >= 1'):
        GuidanceParams(theta_0=0.5)
    with pytest.raises(ParameterError, match='theta_gain: must be >= 0'):
        GuidanceParams(theta_gain=-0.1)


@pytest.mark.parametrize('value', [0.0, -1.0, float('nan'), float('inf')])
def test_delta_must_be_finite_and_positive(value):
    with pytest.raises(ParameterError, match='delta'):
        GuidanceParams(delta=value)
