"""Unit tests of ship_ros.ros_conversions: refusals, normalisation, float casts on the wire."""

import math

import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Float64

from ship_common.frames import yaw_from_quaternion
from ship_ros.ros_conversions import (fill_clock, fill_odometry, fill_path, fill_path_reference,
                                      float64_msg, MAX_POSITION_M, MessageRefused,
                                      odometry_to_measurement, path_reference_to_ned,
                                      quaternion_normalised)


def _wire(msg):
    """Return the message as another node receives it (the rclpy C conversion and CDR)."""
    return deserialize_message(serialize_message(msg), type(msg))


def test_an_int_in_a_float64_field_is_garbled_by_rclpy_but_not_by_our_fills():
    # The trap the fills guard against (rclpy 7.1.6 from the wheels).
    assert _wire(Float64(data=5)).data == 5e-324
    assert _wire(float64_msg(5)).data == 5.0
    assert type(float64_msg(5).data) is float


def test_odometry_fill_with_ints_reads_back_exactly():
    # NED (north 3, east 4), heading 0 (north), u 1, v 0, r 0: ENU (4, 3), yaw pi/2.
    msg = _wire(fill_odometry(Odometry(), 2_000_000_000, 3, 4, 0, 1, 0, 0))
    assert (msg.pose.pose.position.x, msg.pose.pose.position.y) == (4.0, 3.0)
    assert msg.twist.twist.linear.x == 1.0
    m = odometry_to_measurement(msg)
    assert (m.t, m.x, m.y, m.u) == (2.0, 3.0, 4.0, 1.0)
    assert m.psi == pytest.approx(0.0, abs=1e-15)


def test_path_reference_and_path_fills_with_ints_read_back_exactly():
    ref = path_reference_to_ned(_wire(fill_path_reference(PoseStamped(), 0, 10, 20, 0)))
    assert (ref.x_p, ref.y_p) == (10.0, 20.0)
    path = _wire(fill_path(Path(), [(0, 0), (100, 0), (100, 100)], 'map'))
    assert [(p.pose.position.x, p.pose.position.y) for p in path.poses] == [
        (0.0, 0.0), (0.0, 100.0), (100.0, 100.0)]
    # first two point north (ENU yaw pi/2), the last keeps the east-going last segment (0)
    yaws = [yaw_from_quaternion(p.pose.orientation.x, p.pose.orientation.y,
                                p.pose.orientation.z, p.pose.orientation.w)
            for p in path.poses]
    assert yaws == pytest.approx([math.pi / 2, 0.0, 0.0], abs=1e-12)


def _odom(q=(0.0, 0.0, 0.0, 1.0), x=0.0, y=0.0):
    msg = fill_odometry(Odometry(), 0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0)
    o = msg.pose.pose.orientation
    o.x, o.y, o.z, o.w = q
    msg.pose.pose.position.x, msg.pose.pose.position.y = x, y
    return msg


@pytest.mark.parametrize('q', [(0.0, 0.0, 0.0, 0.0), (0.0, 0.0, 1e-9, 0.0),
                               (0.0, 0.0, float('nan'), 1.0), (0.0, 0.0, math.inf, 1.0)])
def test_a_zero_or_non_finite_quaternion_is_refused_not_read_as_yaw_0(q):
    assert math.isnan(yaw_from_quaternion(*q))
    with pytest.raises(MessageRefused, match='quaternion'):
        odometry_to_measurement(_odom(q))
    ps = fill_path_reference(PoseStamped(), 0, 0.0, 0.0, 0.0)
    ps.pose.orientation.x, ps.pose.orientation.y, ps.pose.orientation.z, \
        ps.pose.orientation.w = q
    with pytest.raises(MessageRefused, match='quaternion'):
        path_reference_to_ned(ps)


def test_a_non_unit_quaternion_is_normalised_and_reported():
    # ENU yaw pi/2 (heading north, psi 0) scaled by 2 and by 0.5
    s = math.sqrt(0.5)
    for k in (2.0, 0.5):
        m = odometry_to_measurement(_odom((0.0, 0.0, k * s, k * s)))
        assert m.psi == pytest.approx(0.0, abs=1e-12)
        assert m.q_norm == pytest.approx(k)
        assert quaternion_normalised(m.q_norm)
    assert not quaternion_normalised(odometry_to_measurement(_odom((0.0, 0.0, s, s))).q_norm)


@pytest.mark.parametrize('x, y', [(1e308, 0.0), (0.0, -1e308), (MAX_POSITION_M * 1.001, 0.0),
                                  (float('nan'), 0.0)])
def test_positions_of_absurd_magnitude_are_refused(x, y):
    with pytest.raises(MessageRefused, match='position'):
        odometry_to_measurement(_odom(x=x, y=y))
    ps = fill_path_reference(PoseStamped(), 0, 0.0, 0.0, 0.0)
    ps.pose.position.x, ps.pose.position.y = x, y
    with pytest.raises(MessageRefused, match='position'):
        path_reference_to_ned(ps)


def test_a_position_at_the_bound_is_accepted():
    m = odometry_to_measurement(_odom(x=MAX_POSITION_M, y=-MAX_POSITION_M))
    assert (m.x, m.y) == (-MAX_POSITION_M, MAX_POSITION_M)


def test_non_finite_velocity_is_refused():
    msg = _odom()
    msg.twist.twist.angular.z = float('nan')
    with pytest.raises(MessageRefused, match='non-finite odometry'):
        odometry_to_measurement(msg)


def test_clock_and_path_stamp_fills_split_nanoseconds():
    from rosgraph_msgs.msg import Clock
    c = _wire(fill_clock(Clock(), 586_600_000_001))
    assert (c.clock.sec, c.clock.nanosec) == (586, 600_000_001)
    p = fill_path(Path(), [(0.0, 0.0), (1.0, 0.0)], 'map', 3_500_000_000)
    assert (p.header.stamp.sec, p.header.stamp.nanosec) == (3, 500_000_000)
