"""In-process tests of the waypoint manager node: /path, /path_reference, parameters."""

import math

import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.parameter import Parameter
from std_msgs.msg import Bool

from ship_common.frames import yaw_from_quaternion
from ship_ros.node_support import LATCHED
from ship_ros.ros_conversions import fill_odometry


def test_latched_path_in_map_frame(h):
    paths = h.listen(Path, '/path', LATCHED)
    assert h.spin_until(lambda: paths)
    p = paths[-1]
    assert p.header.frame_id == 'map'
    # 200 m of legs at 0.5 m: 401 points; the first waypoint (0 N, 0 E), the corner (100 N, 0 E)
    # is ENU (0, 100).
    assert len(p.poses) == 401
    corner = p.poses[200].pose.position
    assert (corner.x, corner.y) == pytest.approx((0.0, 100.0))


def test_reference_answers_each_odometry_with_its_stamp(h):
    odom = h.publisher(Odometry, '/odom')
    refs = h.listen(PoseStamped, '/path_reference')
    assert h.wait_matched(odom)
    odom.publish(fill_odometry(Odometry(), 3_500_000_000, 50.0, 2.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: refs)
    r = refs[0]
    assert (r.header.stamp.sec, r.header.stamp.nanosec) == (3, 500_000_000)
    assert r.header.frame_id == 'map'
    # Foot of the normal: (50 N, 0 E) -> ENU (0, 50); leg heading north -> ENU yaw 90 deg.
    assert (r.pose.position.x, r.pose.position.y) == pytest.approx((0.0, 50.0))
    q = r.pose.orientation
    assert yaw_from_quaternion(q.x, q.y, q.z, q.w) == pytest.approx(math.pi / 2)


def test_completion_is_latched(h):
    odom = h.publisher(Odometry, '/odom')
    done = h.listen(Bool, '/mission_complete', LATCHED)
    assert h.wait_matched(odom)
    odom.publish(fill_odometry(Odometry(), 0, 97.0, 1.0, 0.0, 0.4, 0.0, 0.0))
    odom.publish(fill_odometry(Odometry(), 100_000_000, 99.0, 98.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: done and done[-1].data)


def test_nan_odometry_is_dropped(h):
    odom = h.publisher(Odometry, '/odom')
    refs = h.listen(PoseStamped, '/path_reference')
    assert h.wait_matched(odom)
    odom.publish(fill_odometry(Odometry(), 0, float('nan'), 0.0, 0.0, 0.4, 0.0, 0.0))
    # Dropped in the callback, before anything is published: the count is the evidence.
    assert h.spin_until(lambda: h.node.dropped == 1, 30.0)
    assert not refs and h.node.dropped == 1


def test_short_leg_refused_at_run_time_with_its_name(h):
    res = h.node.set_parameters([Parameter('waypoints_ned',
                                           value=[0.0, 0.0, 3.0, 0.0, 100.0, 0.0])])[0]
    assert not res.successful
    assert 'leg 1 (waypoint 1 to 2) is 3 m long' in res.reason
    res = h.node.set_parameters([Parameter('path_type', value='spiral')])[0]
    assert not res.successful and 'path_type' in res.reason


def test_a_too_fine_sample_step_is_coarsened_to_path_max_points(h):
    paths = h.listen(Path, '/path', LATCHED)
    assert h.spin_until(lambda: paths)
    # 200 m at 0.001 m would be 200,001 points (11 MB); 0.0001 m froze the node (2 GB).
    res = h.node.set_parameters([Parameter('path_sample_step', value=0.001)])[0]
    assert res.successful
    assert h.spin_until(lambda: len(paths) == 2, timeout=10.0)
    assert 3 <= len(paths[-1].poses) <= 20000
    used = h.node.diag.values['path_sample_step_m']
    assert used == pytest.approx(200.0 / (20000 - 3 - 2))
    corner = paths[-1].poses
    assert (corner[-1].pose.position.x, corner[-1].pose.position.y) == pytest.approx(
        (100.0, 100.0))


@pytest.mark.parametrize('north', [1e5, 1e7])
def test_a_very_long_leg_gives_a_bounded_path(h, north):
    # 1e7 m at 0.5 m (2e7 points) froze the node; 1e5 m gave 200,001 points.
    paths = h.listen(Path, '/path', LATCHED)
    assert h.spin_until(lambda: paths)
    res = h.node.set_parameters([Parameter('waypoints_ned', value=[0.0, 0.0, north, 0.0])])[0]
    assert res.successful
    assert h.spin_until(lambda: len(paths) == 2, timeout=10.0)
    assert len(paths[-1].poses) <= 20000
    assert paths[-1].poses[-1].pose.position.y == pytest.approx(north)


def test_path_max_points_is_a_bounded_parameter(h):
    res = h.node.set_parameters([Parameter('path_max_points', value=10)])[0]
    assert not res.successful and 'path_max_points' in res.reason


def test_odometry_with_a_zero_quaternion_is_dropped_with_the_reason(h):
    odom = h.publisher(Odometry, '/odom')
    refs = h.listen(PoseStamped, '/path_reference')
    assert h.wait_matched(odom)
    msg = fill_odometry(Odometry(), 0, 10.0, 0.0, 0.0, 0.4, 0.0, 0.0)
    o = msg.pose.pose.orientation
    o.x = o.y = o.z = o.w = 0.0
    odom.publish(msg)
    # Dropped in the callback, before anything is published: the count is the evidence.
    assert h.spin_until(lambda: h.node.dropped == 1, 30.0)
    assert not refs and h.node.dropped == 1
    assert 'zero orientation quaternion' in h.node.diag.message
