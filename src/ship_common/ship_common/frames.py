"""
The one module converting between REP 103 (ENU / FLU) and the paper's NED / FRD notation.

World frames
    ``map`` (REP 103, ENU): x east, y north, yaw counter-clockwise from East.
    NED (paper, Fossen): x north, y east, psi clockwise from North.
Body frames
    ``base_link`` (REP 103, FLU): x forward, y left, z up.
    body (paper, FRD): u forward, v starboard, r clockwise (about z down).
Rudder
    Topics and cores share one sign: positive rudder turns the ship to starboard (REP 103
    rotation about body z-up of the rudder, paper's Nomoto convention, eq. 20 with K > 0).
    Only the hydrodynamic model of ``ship_sim`` uses the SNAME sign, through
    :func:`rudder_to_sname`.

All functions are pure and work on floats; the planar rotations (:func:`body_to_ned`,
:func:`current_body`) and the axis swap (:func:`enu_from_ned`) also work elementwise on numpy
arrays, through the op namespace of :mod:`ship_common.xp`. Message conversion lives in
:mod:`ship_ros.ros_conversions`, which calls these.
"""

import math
from typing import Any, NamedTuple

from ship_common.angles import wrap_to_pi
from ship_common.xp import ops, Ops


class PoseNED(NamedTuple):
    """Planar pose in NED: north x [m], east y [m], heading psi [rad] clockwise from North."""

    x: float
    y: float
    psi: float


class PoseENU(NamedTuple):
    """Planar pose in ENU ``map``: east x [m], north y [m], yaw [rad] ccw from East."""

    x: float
    y: float
    yaw: float


class TwistFRD(NamedTuple):
    """Body velocity in FRD: surge u [m/s], sway v [m/s] (starboard), yaw rate r [rad/s] (cw)."""

    u: float
    v: float
    r: float


class TwistFLU(NamedTuple):
    """Body velocity in FLU ``base_link``: vx [m/s], vy [m/s] (left), wz [rad/s] (ccw)."""

    vx: float
    vy: float
    wz: float


def enu_from_ned(north: Any, east: Any) -> tuple[Any, Any]:
    """Swap a horizontal NED vector (north, east) to ENU (x east, y north)."""
    return east, north


def ned_from_enu(x: Any, y: Any) -> tuple[Any, Any]:
    """Swap a horizontal ENU vector (x east, y north) to NED (north, east)."""
    return y, x


def body_to_ned(u: Any, v: Any, psi: Any, xp: Ops | None = None) -> tuple[Any, Any]:
    """
    Rotate a body vector (u forward, v to starboard) to NED (north, east) at heading psi.

    R(psi) [u, v] = (u cos psi - v sin psi, u sin psi + v cos psi) (Fossen 2011, eq. 2.101).
    Floats or numpy arrays; ``xp``: the op namespace to use (default: that of psi).
    """
    xp = xp or ops(psi)
    c, s = xp.cos(psi), xp.sin(psi)
    return u * c - v * s, u * s + v * c


def current_body(speed: Any, direction: Any, psi: Any) -> tuple[Any, Any]:
    """
    Return a current in body axes (u_c, v_c) [m/s] at heading psi [rad].

    :param speed: current speed V_c [m/s]
    :param direction: direction the current flows toward, beta_c, clockwise from North [rad]
    :param psi: heading, clockwise from North [rad] (a float or a numpy array)
    :returns: (V_c cos(beta_c - psi), V_c sin(beta_c - psi)), surge and sway (to starboard)
    """
    xp = ops(psi)
    return speed * xp.cos(direction - psi), speed * xp.sin(direction - psi)


def yaw_enu_from_psi_ned(psi: float) -> float:
    """Convert heading psi (NED, cw from North) [rad] to ENU yaw (ccw from East) [rad]."""
    return wrap_to_pi(0.5 * math.pi - psi)


def psi_ned_from_yaw_enu(yaw: float) -> float:
    """Convert ENU yaw (ccw from East) [rad] to heading psi (NED, cw from North) [rad]."""
    return wrap_to_pi(0.5 * math.pi - yaw)


def pose_enu_from_ned(pose: PoseNED) -> PoseENU:
    """Convert a NED pose to the ENU ``map`` frame."""
    return PoseENU(*enu_from_ned(pose.x, pose.y), yaw_enu_from_psi_ned(pose.psi))


def pose_ned_from_enu(pose: PoseENU) -> PoseNED:
    """Convert an ENU ``map`` pose to NED."""
    return PoseNED(*ned_from_enu(pose.x, pose.y), psi_ned_from_yaw_enu(pose.yaw))


def twist_flu_from_frd(tw: TwistFRD) -> TwistFLU:
    """Convert a body twist from FRD to FLU (y and z axes flip)."""
    return TwistFLU(tw.u, -tw.v, -tw.r)


def twist_frd_from_flu(tw: TwistFLU) -> TwistFRD:
    """Convert a body twist from FLU to FRD (y and z axes flip)."""
    return TwistFRD(tw.vx, -tw.vy, -tw.wz)


def rudder_to_sname(delta: float) -> float:
    """Map the suite's rudder angle (positive turns to starboard) [rad] to SNAME's sign [rad]."""
    return -delta


def rudder_from_sname(delta_sname: float) -> float:
    """Map an SNAME rudder angle (positive turns to port) [rad] to the suite's sign [rad]."""
    return -delta_sname


def quaternion_from_yaw(yaw: float) -> tuple[float, float, float, float]:
    """Return the unit quaternion (x, y, z, w) of a rotation by yaw [rad] about z."""
    return (0.0, 0.0, math.sin(0.5 * yaw), math.cos(0.5 * yaw))


#: Quaternions shorter than this carry no rotation (a zero quaternion is not a yaw of 0).
MIN_QUATERNION_NORM = 1e-6


def quaternion_norm(x: float, y: float, z: float, w: float) -> float:
    """Return the Euclidean norm of a quaternion (NaN or inf when a component is)."""
    return math.sqrt(x * x + y * y + z * z + w * w)


def yaw_from_quaternion(x: float, y: float, z: float, w: float) -> float:
    """
    Return the yaw [rad] of a quaternion (the z-y-x Euler angle), wrapped to [-pi, pi).

    The quaternion is normalised first, so any non-zero multiple of a rotation gives its yaw
    (ROS does not promise unit quaternions on the wire). A zero, near-zero or non-finite
    quaternion has no rotation: the result is NaN, never 0 (callers refuse it;
    ``ros_conversions`` says why).
    """
    n = quaternion_norm(x, y, z, w)
    if not (math.isfinite(n) and n >= MIN_QUATERNION_NORM):
        return float('nan')
    if n != 1.0:
        x, y, z, w = x / n, y / n, z / n, w / n
    return wrap_to_pi(math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z)))
