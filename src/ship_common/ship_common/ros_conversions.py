"""
Message conversions between the topics (REP 103) and the cores (NED), through ``frames``.

The only module that reads or fills geometry fields of messages; every node uses it.
"""

import math
from typing import Any, NamedTuple, Sequence

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry

from ship_common.frames import (PoseENU, PoseNED, psi_ned_from_yaw_enu, quaternion_from_yaw,
                                TwistFLU, twist_flu_from_frd, TwistFRD, twist_frd_from_flu,
                                pose_enu_from_ned, pose_ned_from_enu, yaw_enu_from_psi_ned,
                                yaw_from_quaternion)
from ship_common.timeutil import split_ns, to_ns, to_seconds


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

    def finite(self) -> bool:
        """Return True when every field is finite."""
        return all(math.isfinite(f) for f in self[2:])


def measurement_from_fields(sec: int, nanosec: int, px: float, py: float, qx: float,
                            qy: float, qz: float, qw: float, vx: float, vy: float,
                            wz: float) -> Measurement:
    """
    Convert the Odometry fields the suite uses to NED / FRD.

    Stamp, position in ``map`` (ENU), orientation, and twist in ``base_link`` (FLU); a
    non-finite quaternion gives a NaN heading. Both the nodes (message objects) and the bag
    reader (raw CDR) go through here.
    """
    yaw = yaw_from_quaternion(qx, qy, qz, qw) if all(
        math.isfinite(c) for c in (qx, qy, qz, qw)) else float('nan')
    ned = pose_ned_from_enu(PoseENU(px, py, yaw))
    tw = twist_frd_from_flu(TwistFLU(vx, vy, wz))
    return Measurement(to_ns(sec, nanosec), to_seconds(sec, nanosec), ned.x, ned.y, ned.psi,
                       tw.u, tw.v, tw.r)


def odometry_to_measurement(msg: Odometry) -> Measurement:
    """Convert nav_msgs/Odometry (pose in ``map`` ENU, twist in ``base_link`` FLU) to NED."""
    st, p, q = msg.header.stamp, msg.pose.pose.position, msg.pose.pose.orientation
    tw = msg.twist.twist
    return measurement_from_fields(st.sec, st.nanosec, p.x, p.y, q.x, q.y, q.z, q.w,
                                   tw.linear.x, tw.linear.y, tw.angular.z)


def fill_odometry(msg: Odometry, stamp_ns: int, x: float, y: float, psi: float, u: float,
                  v: float, r: float, frame_id: str = 'map',
                  child_frame_id: str = 'base_link') -> Odometry:
    """Fill an Odometry from a NED pose and FRD velocity over ground; return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    enu = pose_enu_from_ned(PoseNED(x, y, psi))
    msg.pose.pose.position.x = enu.x
    msg.pose.pose.position.y = enu.y
    msg.pose.pose.position.z = 0.0
    qx, qy, qz, qw = quaternion_from_yaw(enu.yaw)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = qx, qy, qz, qw
    flu = twist_flu_from_frd(TwistFRD(u, v, r))
    msg.twist.twist.linear.x = flu.vx
    msg.twist.twist.linear.y = flu.vy
    msg.twist.twist.linear.z = 0.0
    msg.twist.twist.angular.z = flu.wz
    return msg


class PathPose(NamedTuple):
    """A path reference in NED: origin (x_p, y_p) [m] and gamma_p [rad]."""

    stamp_ns: int
    x_p: float
    y_p: float
    gamma_p: float

    def finite(self) -> bool:
        """Return True when every field is finite."""
        return all(math.isfinite(f) for f in self[1:])


def fill_path_reference(msg: PoseStamped, stamp_ns: int, x_p: float, y_p: float,
                        gamma_p: float, frame_id: str = 'map') -> PoseStamped:
    """Fill a PoseStamped with the path-tangential frame (NED in, ENU out); return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id
    enu = pose_enu_from_ned(PoseNED(x_p, y_p, gamma_p))
    msg.pose.position.x, msg.pose.position.y, msg.pose.position.z = enu.x, enu.y, 0.0
    o = msg.pose.orientation
    o.x, o.y, o.z, o.w = quaternion_from_yaw(enu.yaw)
    return msg


def path_reference_to_ned(msg: PoseStamped) -> PathPose:
    """Convert a /path_reference PoseStamped (ENU) to NED."""
    q = msg.pose.orientation
    yaw = yaw_from_quaternion(q.x, q.y, q.z, q.w)
    ned = pose_ned_from_enu(PoseENU(msg.pose.position.x, msg.pose.position.y, yaw))
    st = msg.header.stamp
    return PathPose(to_ns(st.sec, st.nanosec), ned.x, ned.y, ned.psi)


def heading_to_topic(psi_d: float) -> float:
    """Desired heading psi_d (NED) [rad] to the /heading_ref value (ENU yaw) [rad]."""
    return yaw_enu_from_psi_ned(psi_d)


def heading_from_topic(yaw: float) -> float:
    """/heading_ref value (ENU yaw) [rad] to psi_d (NED) [rad]."""
    return psi_ned_from_yaw_enu(yaw)


def fill_path(msg: Any, points_ned: Sequence[Sequence[float]], frame_id: str = 'map',
              stamp_ns: int | None = None) -> Any:
    """
    Fill a nav_msgs/Path with points (north, east) [m] (NED in, ENU out); return it.

    Each pose is oriented along the segment to the next point (the last along the one before).
    ``stamp_ns`` stamps the header (the poses keep a zero stamp); None leaves it as it is.
    """
    if stamp_ns is not None:
        msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id
    pts = [(float(n), float(e)) for n, e in points_ned]
    poses = []
    for i, (n, e) in enumerate(pts):
        j = min(i, len(pts) - 2)
        gamma = (math.atan2(pts[j + 1][1] - pts[j][1], pts[j + 1][0] - pts[j][0])
                 if len(pts) > 1 else 0.0)
        enu = pose_enu_from_ned(PoseNED(n, e, gamma))
        ps = PoseStamped()
        ps.header.frame_id = frame_id
        ps.pose.position.x, ps.pose.position.y = enu.x, enu.y
        o = ps.pose.orientation
        o.x, o.y, o.z, o.w = quaternion_from_yaw(enu.yaw)
        poses.append(ps)
    msg.poses = poses
    return msg


def path_to_points_ned(msg: Any) -> list[tuple[float, float]]:
    """Positions of a nav_msgs/Path's poses (``map``, ENU) as (north, east) [m]."""
    out = []
    for ps in msg.poses:
        ned = pose_ned_from_enu(PoseENU(float(ps.pose.position.x), float(ps.pose.position.y),
                                        0.0))
        out.append((ned.x, ned.y))
    return out


def fill_vector_ned(msg: Any, stamp_ns: int, north: float, east: float,
                    frame_id: str = 'map') -> Any:
    """Fill a geometry_msgs/Vector3Stamped with a horizontal NED vector, as ENU; return it."""
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id
    msg.vector.x, msg.vector.y, msg.vector.z = float(east), float(north), 0.0
    return msg
