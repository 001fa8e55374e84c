"""
Message conversions between the topics (REP 103) and the cores (NED), through ``frames``.

The only module that reads or fills the fields of the suite's messages; every node uses it.

Reading refuses what no core can use, with a reason (:class:`MessageRefused`): a zero or
non-finite quaternion (it has no rotation, so no heading; reading it as yaw 0 would invent
one), a non-finite field, or a position farther than :data:`MAX_POSITION_M` from the origin
of ``map`` (a huge one overflows the cross-track error). A non-unit quaternion is normalised
and reported (``q_norm``).

Filling casts every float64 field with ``float()``: rclpy 7.1.6 from the wheels sends an int
assigned to a float64 field as 5e-324, without a word (the local object still shows the int).
"""

import math
from typing import Any, Iterable, NamedTuple

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import Float64

from ship_common.frames import (enu_from_ned, MIN_QUATERNION_NORM, ned_from_enu, PoseENU,
                                PoseNED, psi_ned_from_yaw_enu, quaternion_from_yaw,
                                quaternion_norm, TwistFLU, twist_flu_from_frd, TwistFRD,
                                twist_frd_from_flu, pose_enu_from_ned, pose_ned_from_enu,
                                yaw_enu_from_psi_ned, yaw_from_quaternion)
from ship_common.timeutil import split_ns, to_ns, to_seconds

#: Largest accepted |x|, |y| of a position in ``map`` [m]: the range of the waypoints
#: (``waypoints_ned``), 10,000 km, far past any local ENU frame.
MAX_POSITION_M = 1e7

#: A quaternion whose squared norm differs from 1 by more than this is reported as
#: normalised (the tolerance tf2 applies before it refuses one).
QUATERNION_NORM_TOLERANCE = 0.01


class MessageRefused(ValueError):
    """A message no core can use; ``reason`` says why (for logs and /diagnostics)."""

    def __init__(self, reason: str) -> None:
        super().__init__(reason)
        self.reason = reason


def quaternion_problem(q_norm: float) -> str:
    """Return why a quaternion of norm ``q_norm`` is refused, or '' when it is usable."""
    if not math.isfinite(q_norm):
        return 'non-finite orientation quaternion'
    if not q_norm >= MIN_QUATERNION_NORM:
        return 'zero orientation quaternion (norm %.3g): it has no heading' % q_norm
    return ''


def quaternion_normalised(q_norm: float) -> bool:
    """Return True when a quaternion of this norm was noticeably non-unit (and normalised)."""
    return abs(q_norm * q_norm - 1.0) > QUATERNION_NORM_TOLERANCE


def position_problem(x: float, y: float) -> str:
    """Return why a position [m] is refused (non-finite or beyond MAX_POSITION_M), or ''."""
    if not (math.isfinite(x) and math.isfinite(y)):
        return 'non-finite position'
    if abs(x) > MAX_POSITION_M or abs(y) > MAX_POSITION_M:
        return 'position (%.3g, %.3g) m is beyond +-%.0e m' % (x, y, MAX_POSITION_M)
    return ''


def float64_msg(value: float) -> Float64:
    """Return a std_msgs/Float64 holding ``float(value)`` (never an int on the wire)."""
    return Float64(data=float(value))


class Measurement(NamedTuple):
    """What the guidance and autopilot need of one odometry message, in NED / FRD."""

    stamp_ns: int   #: header stamp [ns]
    t: float        #: header stamp [s]
    x: float        #: north [m]
    y: float        #: east [m]
    psi: float      #: heading, clockwise from North [rad]
    u: float        #: surge over ground [m/s]
    v: float        #: sway over ground [m/s], starboard
    r: float        #: yaw rate, clockwise [rad/s]
    q_norm: float = 1.0  #: norm of the orientation quaternion as received (normalised)

    def finite(self) -> bool:
        """Return True when every field is finite."""
        return all(math.isfinite(f) for f in self[2:])

    def problem(self) -> str:
        """Return why no core can use this measurement, or '' (see the module docstring)."""
        why = quaternion_problem(self.q_norm) or position_problem(self.x, self.y)
        if not why and not self.finite():
            why = 'non-finite odometry'
        return why


def measurement_from_fields(sec: int, nanosec: int, px: float, py: float, qx: float,
                            qy: float, qz: float, qw: float, vx: float, vy: float,
                            wz: float) -> Measurement:
    """
    Convert the Odometry fields the suite uses to NED / FRD.

    Stamp, position in ``map`` (ENU), orientation, and twist in ``base_link`` (FLU); the
    quaternion is normalised, and a zero or non-finite one gives a NaN heading (``problem()``
    says why). Both the nodes (message objects) and the bag reader (raw CDR) go through here.
    """
    yaw = yaw_from_quaternion(qx, qy, qz, qw)
    ned = pose_ned_from_enu(PoseENU(px, py, yaw))
    tw = twist_frd_from_flu(TwistFLU(vx, vy, wz))
    return Measurement(to_ns(sec, nanosec), to_seconds(sec, nanosec), ned.x, ned.y, ned.psi,
                       tw.u, tw.v, tw.r, quaternion_norm(qx, qy, qz, qw))


def odometry_to_measurement(msg: Odometry) -> Measurement:
    """
    Convert nav_msgs/Odometry (pose in ``map`` ENU, twist in ``base_link`` FLU) to NED.

    :raises MessageRefused: a zero or non-finite quaternion, a non-finite field, or a position
        beyond MAX_POSITION_M
    """
    st, p, q = msg.header.stamp, msg.pose.pose.position, msg.pose.pose.orientation
    tw = msg.twist.twist
    m = measurement_from_fields(st.sec, st.nanosec, p.x, p.y, q.x, q.y, q.z, q.w,
                                tw.linear.x, tw.linear.y, tw.angular.z)
    why = m.problem()
    if why:
        raise MessageRefused(why)
    return m


def fill_clock(msg: Any, stamp_ns: int) -> Any:
    """Fill a rosgraph_msgs/Clock with the time ``stamp_ns`` [ns]; return it."""
    msg.clock.sec, msg.clock.nanosec = split_ns(int(stamp_ns))
    return msg


def fill_odometry(msg: Odometry, stamp_ns: int, x: float, y: float, psi: float, u: float,
                  v: float, r: float, frame_id: str = 'map',
                  child_frame_id: str = 'base_link') -> Odometry:
    """Fill an Odometry from a NED pose and FRD velocity over ground; return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    enu = pose_enu_from_ned(PoseNED(float(x), float(y), float(psi)))
    msg.pose.pose.position.x = float(enu.x)
    msg.pose.pose.position.y = float(enu.y)
    msg.pose.pose.position.z = 0.0
    qx, qy, qz, qw = quaternion_from_yaw(enu.yaw)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = float(qx), float(qy), float(qz), float(qw)
    flu = twist_flu_from_frd(TwistFRD(float(u), float(v), float(r)))
    msg.twist.twist.linear.x = float(flu.vx)
    msg.twist.twist.linear.y = float(flu.vy)
    msg.twist.twist.linear.z = 0.0
    msg.twist.twist.angular.z = float(flu.wz)
    return msg


def fill_odometry_covariance(msg: Odometry, position: float, heading: float, velocity: float,
                             yaw_rate: float) -> Odometry:
    """
    Fill the diagonals of an Odometry's pose and twist covariances; return it.

    Row-major 6 x 6 (x, y, z, rotation about x, y, z): the pose's x and y (ENU east, north)
    get ``position`` [m^2], its yaw ``heading`` [rad^2]; the twist's vx and vy (FLU)
    ``velocity`` [(m/s)^2], its yaw rate ``yaw_rate`` [(rad/s)^2]. The plane's other degrees of
    freedom are exact in the 3-DOF model (0).
    """
    pc, tc = msg.pose.covariance, msg.twist.covariance
    pc[0] = pc[7] = float(position)
    pc[35] = float(heading)
    tc[0] = tc[7] = float(velocity)
    tc[35] = float(yaw_rate)
    return msg


class PathPose(NamedTuple):
    """A path reference in NED: origin (x_p, y_p) [m] and gamma_p [rad]."""

    stamp_ns: int
    x_p: float
    y_p: float
    gamma_p: float
    q_norm: float = 1.0  #: norm of the orientation quaternion as received (normalised)

    def finite(self) -> bool:
        """Return True when every field is finite."""
        return all(math.isfinite(f) for f in self[1:])


def fill_path_reference(msg: PoseStamped, stamp_ns: int, x_p: float, y_p: float,
                        gamma_p: float, frame_id: str = 'map') -> PoseStamped:
    """Fill a PoseStamped with the path-tangential frame (NED in, ENU out); return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id
    _fill_pose(msg, pose_enu_from_ned(PoseNED(float(x_p), float(y_p), float(gamma_p))))
    return msg


def fill_transform(msg: Any, stamp_ns: int, x: float, y: float, psi: float, parent: str,
                   child: str) -> Any:
    """Fill a geometry_msgs/TransformStamped ``parent -> child`` from a NED pose; return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = parent
    msg.child_frame_id = child
    enu = pose_enu_from_ned(PoseNED(float(x), float(y), float(psi)))
    t, r = msg.transform.translation, msg.transform.rotation
    t.x, t.y, t.z = float(enu.x), float(enu.y), 0.0
    r.x, r.y, r.z, r.w = (float(c) for c in quaternion_from_yaw(enu.yaw))
    return msg


def frame_prefix(namespace: str) -> str:
    """
    Return the frame prefix of a node in ``namespace``: ``/v1`` -> ``v1/``, ``/`` -> ''.

    The frames of a vessel (base_link) are prefixed so that the trees of several vessels can
    share one /tf; the world frame (map) is shared and never prefixed.
    """
    ns = namespace.strip('/')
    return ns + '/' if ns else ''


def _fill_pose(msg: PoseStamped, enu: PoseENU) -> None:
    p, o = msg.pose.position, msg.pose.orientation
    p.x, p.y, p.z = float(enu.x), float(enu.y), 0.0
    o.x, o.y, o.z, o.w = (float(c) for c in quaternion_from_yaw(enu.yaw))


def path_reference_to_ned(msg: PoseStamped) -> PathPose:
    """
    Convert a /path_reference PoseStamped (ENU) to NED.

    :raises MessageRefused: a zero or non-finite quaternion, or a non-finite or absurd
        position (as for odometry)
    """
    q, p = msg.pose.orientation, msg.pose.position
    q_norm = quaternion_norm(q.x, q.y, q.z, q.w)
    why = quaternion_problem(q_norm) or position_problem(p.x, p.y)
    if why:
        raise MessageRefused(why)
    ned = pose_ned_from_enu(PoseENU(p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w)))
    st = msg.header.stamp
    return PathPose(to_ns(st.sec, st.nanosec), ned.x, ned.y, ned.psi, q_norm)


def fill_path(msg: Path, points_ned: Iterable[tuple[float, float]], frame_id: str = 'map',
              stamp_ns: int | None = None) -> Path:
    """
    Fill a nav_msgs/Path with points (north, east) [m] in NED (ENU out); return it.

    Each pose is oriented along the path (the direction to the next point; the last one
    keeps the direction of the last segment). ``stamp_ns`` stamps the header (the poses keep
    a zero stamp); None leaves it as it is.
    """
    pts = [(float(n), float(e)) for n, e in points_ned]
    if stamp_ns is not None:
        msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id
    poses = []
    for i, (n, e) in enumerate(pts):
        j = min(i, len(pts) - 2)
        gamma = math.atan2(pts[j + 1][1] - pts[j][1], pts[j + 1][0] - pts[j][0]) \
            if len(pts) > 1 else 0.0
        ps = PoseStamped()
        ps.header.frame_id = frame_id
        _fill_pose(ps, pose_enu_from_ned(PoseNED(n, e, gamma)))
        poses.append(ps)
    msg.poses = poses
    return msg


def heading_to_topic(psi_d: float) -> float:
    """Desired heading psi_d (NED) [rad] to the /heading_ref value (ENU yaw) [rad]."""
    return yaw_enu_from_psi_ned(psi_d)


def heading_from_topic(yaw: float) -> float:
    """/heading_ref value (ENU yaw) [rad] to psi_d (NED) [rad]."""
    return psi_ned_from_yaw_enu(yaw)


def path_to_points_ned(msg: Any) -> list[tuple[float, float]]:
    """Positions of a nav_msgs/Path's poses (``map``, ENU) as (north, east) [m]."""
    return [ned_from_enu(float(ps.pose.position.x), float(ps.pose.position.y))
            for ps in msg.poses]


def fill_vector_ned(msg: Any, stamp_ns: int, north: float, east: float,
                    frame_id: str = 'map') -> Any:
    """Fill a geometry_msgs/Vector3Stamped with a horizontal NED vector, as ENU; return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id
    x, y = enu_from_ned(float(north), float(east))
    msg.vector.x, msg.vector.y, msg.vector.z = x, y, 0.0
    return msg
