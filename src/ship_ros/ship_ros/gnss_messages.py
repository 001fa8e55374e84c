"""
GNSS message conversions: NavSatFix, a compass heading (Imu) and fix_velocity <-> GnssSample.

The GNSS counterpart of :mod:`ship_ros.ros_conversions` (same rules: every float64 field cast
with ``float()``, refusals with a reason as :class:`ship_ros.ros_conversions.MessageRefused`).
The three messages are what vessel GNSS drivers publish: ``sensor_msgs/NavSatFix`` on ``fix``,
a dual-antenna compass's heading as the orientation of a ``sensor_msgs/Imu`` (ENU yaw, REP 103;
u-blox's ``navheading``, robot_localization's ``imu`` input) and the velocity over ground in
ENU as ``geometry_msgs/TwistWithCovarianceStamped`` on ``fix_velocity``.
"""

import math

from geometry_msgs.msg import TwistWithCovarianceStamped
from sensor_msgs.msg import Imu, NavSatFix, NavSatStatus

from ship_common.frames import quaternion_from_yaw, quaternion_norm, yaw_from_quaternion
from ship_common.geodesy import check_lat_lon, GnssSample
from ship_common.params import ParameterError
from ship_common.timeutil import split_ns, to_ns
from ship_ros.ros_conversions import MessageRefused, quaternion_problem


def _stamp(msg: object, stamp_ns: int, frame_id: str) -> None:
    msg.header.stamp.sec, msg.header.stamp.nanosec = split_ns(stamp_ns)
    msg.header.frame_id = frame_id


def fill_gnss(fix: NavSatFix, heading: Imu, velocity: TwistWithCovarianceStamped,
              stamp_ns: int, sample: GnssSample, frame_id: str = 'gnss') -> None:
    """Fill the three GNSS messages of one sample, all stamped ``stamp_ns``."""
    for msg in (fix, heading, velocity):
        _stamp(msg, stamp_ns, frame_id)
    fix.status.status = NavSatStatus.STATUS_FIX
    fix.status.service = NavSatStatus.SERVICE_GPS
    fix.latitude, fix.longitude = float(sample.lat_deg), float(sample.lon_deg)
    fix.altitude = float(sample.alt_m)
    fix.position_covariance_type = NavSatFix.COVARIANCE_TYPE_UNKNOWN
    qx, qy, qz, qw = quaternion_from_yaw(sample.yaw_enu)
    o = heading.orientation
    o.x, o.y, o.z, o.w = float(qx), float(qy), float(qz), float(qw)
    heading.angular_velocity.z = float(sample.wz)
    heading.linear_acceleration_covariance[0] = -1.0    # REP 145: no acceleration
    lin = velocity.twist.twist.linear
    lin.x, lin.y, lin.z = float(sample.v_east), float(sample.v_north), 0.0


def fix_stamp_ns(msg: object) -> int:
    """Return the header stamp of a GNSS message [ns]."""
    return to_ns(msg.header.stamp.sec, msg.header.stamp.nanosec)


def gnss_from_messages(fix: NavSatFix, heading: Imu,
                       velocity: TwistWithCovarianceStamped) -> GnssSample:
    """
    Read one GNSS sample from its three messages.

    :raises MessageRefused: no fix (status below STATUS_FIX), a latitude or longitude out of
        range or not finite, a zero or non-finite heading quaternion, a non-finite velocity
    """
    if fix.status.status < NavSatStatus.STATUS_FIX:
        raise MessageRefused('no fix (status %d)' % fix.status.status)
    try:
        check_lat_lon(fix.latitude, fix.longitude, 'fix')
    except ParameterError as exc:
        raise MessageRefused(exc.reason) from None
    q = heading.orientation
    why = quaternion_problem(quaternion_norm(q.x, q.y, q.z, q.w))
    if why:
        raise MessageRefused('heading: %s' % why)
    lin = velocity.twist.twist.linear
    values = (fix.altitude, heading.angular_velocity.z, lin.x, lin.y)
    if not all(math.isfinite(v) for v in values):
        raise MessageRefused('non-finite height, yaw rate or velocity')
    return GnssSample(fix.latitude, fix.longitude, fix.altitude,
                      yaw_from_quaternion(q.x, q.y, q.z, q.w), heading.angular_velocity.z,
                      lin.x, lin.y)
