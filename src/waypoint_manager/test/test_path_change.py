"""In-process node test: a new path after the mission completed, by parameter or /waypoints."""

import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path
from rclpy.parameter import Parameter
from std_msgs.msg import Bool

from ship_common.frames import yaw_from_quaternion
from ship_ros.node_support import LATCHED
from ship_ros.ros_conversions import fill_odometry, fill_path
from waypoint_manager import diag_keys as K

#: (0, 0) -> (0 N, 50 E) -> (40 N, 50 E): east 50 m, then north 40 m.
NEW = [(0.0, 0.0), (0.0, 50.0), (40.0, 50.0)]


def _complete_the_l_path(h, odom, done):
    """Drive the L-path's mission (conftest) to completion: corner, then the last waypoint."""
    odom.publish(fill_odometry(Odometry(), 0, 97.0, 1.0, 0.0, 0.4, 0.0, 0.0))
    odom.publish(fill_odometry(Odometry(), 100_000_000, 99.0, 98.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: done and done[-1].data)
    assert h.node.state.complete


@pytest.mark.parametrize('how', ['parameter', 'topic'])
def test_a_new_path_after_completion_restarts_at_leg_1(h, how):
    odom = h.publisher(Odometry, '/odom')
    done = h.listen(Bool, '/mission_complete', LATCHED)
    paths = h.listen(Path, '/path', LATCHED)
    refs = h.listen(PoseStamped, '/path_reference')
    diags = h.listen(DiagnosticArray, '/diagnostics')
    assert h.wait_matched(odom) and h.spin_until(lambda: paths)
    assert len(paths[-1].poses) == 401            # the L-path: 200 m at 0.5 m
    _complete_the_l_path(h, odom, done)
    n_paths, n_done = len(paths), len(done)
    if how == 'parameter':
        res = h.node.set_parameters([Parameter('waypoints_ned',
                                               value=[c for p in NEW for c in p])])[0]
        assert res.successful, res.reason
    else:
        pub = h.publisher(Path, '/waypoints', LATCHED)
        assert h.wait_matched(pub)
        pub.publish(fill_path(Path(), NEW, 'map'))
    # A new /path (90 m at 0.5 m: 181 poses; its end (40 N, 50 E) is ENU (50, 40)) and
    # /mission_complete false again, both latched.
    assert h.spin_until(lambda: len(paths) > n_paths and len(done) > n_done)
    assert len(paths[-1].poses) == 181
    end = paths[-1].poses[-1].pose.position
    assert (end.x, end.y) == pytest.approx((50.0, 40.0))
    assert done[-1].data is False
    assert h.node.state.leg == 0 and not h.node.state.complete
    # The next state is answered on the new first leg: 1 m north of it, 20 m along, its
    # reference is the foot (0 N, 20 E) = ENU (20, 0) with the leg's direction east, ENU yaw 0.
    odom.publish(fill_odometry(Odometry(), 200_000_000, 1.0, 20.0, math.pi / 2, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: refs and refs[-1].header.stamp.nanosec == 200_000_000)
    r = refs[-1]
    assert (r.pose.position.x, r.pose.position.y) == pytest.approx((20.0, 0.0))
    q = r.pose.orientation
    assert yaw_from_quaternion(q.x, q.y, q.z, q.w) == pytest.approx(0.0, abs=1e-12)
    assert h.node.state.theta == pytest.approx(20.0)

    def status():
        st = [s for m in diags for s in m.status if s.name == K.STATUS_NAME]
        return {kv.key: kv.value for kv in st[-1].values} if st else {}
    assert h.spin_until(lambda: status().get(K.LEG) == '1' and status().get(K.LEGS) == '2')
    assert status()[K.MISSION_COMPLETE] == 'false'
    # And the new mission completes in its turn (within R = 5 m of (40 N, 50 E) on leg 2).
    odom.publish(fill_odometry(Odometry(), 300_000_000, 2.0, 48.0, 0.0, 0.4, 0.0, 0.0))
    odom.publish(fill_odometry(Odometry(), 400_000_000, 37.0, 51.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: done[-1].data is True)
