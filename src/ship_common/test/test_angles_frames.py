"""Unit tests of the one wrap helper and the one frames module."""

import math

import pytest

from ship_common.angles import angle_diff, wrap_to_pi
from ship_common.frames import (PoseENU, PoseNED, TwistFLU, TwistFRD, pose_enu_from_ned,
                                pose_ned_from_enu, psi_ned_from_yaw_enu, quaternion_from_yaw,
                                rudder_from_sname, rudder_to_sname, twist_flu_from_frd,
                                twist_frd_from_flu, yaw_enu_from_psi_ned, yaw_from_quaternion)


@pytest.mark.parametrize('angle, expected', [
    (0.0, 0.0),
    (math.pi, -math.pi),            # the pinned end: +pi maps to -pi
    (-math.pi, -math.pi),
    (3.0 * math.pi, -math.pi),
    (-3.0 * math.pi, -math.pi),
    (2.0 * math.pi, 0.0),
    (-4.0 * math.pi, 0.0),
    (7.0, 7.0 - 2.0 * math.pi),
    (-7.0, -7.0 + 2.0 * math.pi),
    (math.pi - 1e-9, math.pi - 1e-9),
    (-1e-300, -1e-300),
])
def test_wrap_to_pi(angle, expected):
    got = wrap_to_pi(angle)
    assert -math.pi <= got < math.pi
    assert got == pytest.approx(expected, abs=1e-12)


def test_angle_diff_goes_the_short_way():
    assert angle_diff(math.radians(179.0), math.radians(-179.0)) == pytest.approx(
        math.radians(-2.0))
    assert angle_diff(math.radians(-179.0), math.radians(179.0)) == pytest.approx(
        math.radians(2.0))


def test_wrap_of_nan_is_nan():
    assert math.isnan(wrap_to_pi(float('nan')))


def test_wrap_works_elementwise_on_arrays():
    import numpy as np
    a = np.array([0.0, math.pi, -math.pi, 3.0 * math.pi, 7.0, -1e-300, float('nan')])
    got = wrap_to_pi(a)
    for x, g in zip(a[:-1], got[:-1]):
        assert g == wrap_to_pi(float(x))
    assert math.isnan(got[-1])
    assert isinstance(wrap_to_pi(1.0), float)


@pytest.mark.parametrize('psi_deg, yaw_deg', [(0.0, 90.0), (90.0, 0.0), (180.0, -90.0),
                                              (-90.0, -180.0), (26.0, 64.0)])
def test_heading_to_yaw(psi_deg, yaw_deg):
    # North (psi 0) is ENU yaw +90 deg; East (psi 90) is yaw 0; West is yaw 180 = -180.
    assert yaw_enu_from_psi_ned(math.radians(psi_deg)) == pytest.approx(math.radians(yaw_deg))
    assert psi_ned_from_yaw_enu(math.radians(yaw_deg)) == pytest.approx(
        wrap_to_pi(math.radians(psi_deg)))


def test_pose_swaps_axes():
    enu = pose_enu_from_ned(PoseNED(10.0, 20.0, 0.0))
    assert enu == PoseENU(20.0, 10.0, pytest.approx(math.pi / 2))
    back = pose_ned_from_enu(enu)
    assert back.x == 10.0 and back.y == 20.0 and back.psi == pytest.approx(0.0)


def test_twist_flips_lateral_and_yaw():
    assert twist_flu_from_frd(TwistFRD(1.0, 0.5, 0.1)) == TwistFLU(1.0, -0.5, -0.1)
    assert twist_frd_from_flu(TwistFLU(1.0, -0.5, -0.1)) == TwistFRD(1.0, 0.5, 0.1)


def test_rudder_sign_maps_to_sname():
    # The suite's positive rudder turns to starboard; SNAME's positive turns to port.
    assert rudder_to_sname(0.3) == -0.3
    assert rudder_from_sname(rudder_to_sname(0.3)) == 0.3


@pytest.mark.parametrize('yaw', [0.0, 0.5, -2.0, math.pi - 1e-6, -math.pi])
def test_quaternion_round_trip(yaw):
    q = quaternion_from_yaw(yaw)
    assert math.fsum(c * c for c in q) == pytest.approx(1.0)
    assert yaw_from_quaternion(*q) == pytest.approx(wrap_to_pi(yaw), abs=1e-12)
