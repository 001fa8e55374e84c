"""In-process node tests: /waypoints at run time, /current_estimate, /mission_failed."""

import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Vector3Stamped
from nav_msgs.msg import Odometry, Path
from std_msgs.msg import Bool, Float64, String

from ship_common.angles import wrap_to_pi
from ship_ros.node_support import LATCHED
from ship_ros.ros_conversions import fill_odometry, fill_path
from waypoint_manager import diag_keys as K


def diag_values(msgs):
    """Key/values of the waypoint manager's last status."""
    st = [s for m in msgs for s in m.status if s.name == K.STATUS_NAME][-1]
    return st, {kv.key: kv.value for kv in st.values}


def send(h, points_ned, qos=LATCHED, frame='map'):
    pub = h.publisher(Path, '/waypoints', qos)
    assert h.wait_matched(pub)
    pub.publish(fill_path(Path(), points_ned, frame))
    return pub


@pytest.mark.parametrize('qos', [LATCHED, 10], ids=['transient_local', 'volatile'])
def test_good_waypoints_replace_the_path(h, qos):
    paths = h.listen(Path, '/path', LATCHED)
    diags = h.listen(DiagnosticArray, '/diagnostics')
    assert h.spin_until(lambda: paths)
    send(h, [(0.0, 0.0), (0.0, 50.0)], qos)
    assert h.spin_until(lambda: len(paths) >= 2)
    assert len(paths[-1].poses) == 101          # 50 m at 0.5 m
    end = paths[-1].poses[-1].pose.position
    assert (end.x, end.y) == pytest.approx((50.0, 0.0))    # NED (0, 50) is ENU (50, 0)
    assert h.node.params.value.waypoints_ned == (0.0, 0.0, 0.0, 50.0)
    assert h.spin_until(lambda: any('new waypoints from /waypoints: 1 legs' in s.message
                                    for m in diags for s in m.status))


@pytest.mark.parametrize('points, frame, reason', [
    ([(0.0, 0.0)], 'map', 'needs at least two poses, got 1'),
    ([(0.0, 0.0), (0.0, 0.0), (10.0, 0.0)], 'map', 'waypoints 1 and 2 are equal'),
    ([(0.0, 0.0), (float('nan'), 1.0)], 'map', 'finite'),
    ([(0.0, 0.0), (50.0, 0.0)], 'odom', "frame_id is 'odom', expected 'map'"),
])
def test_bad_waypoints_are_refused_and_the_old_path_kept(h, points, frame, reason):
    diags = h.listen(DiagnosticArray, '/diagnostics')
    old = h.node.params.value.waypoints_ned
    send(h, points, frame=frame)
    assert h.spin_until(lambda: diags and reason in diag_values(diags)[1].get(
        K.WAYPOINTS_REFUSED, ''))
    st, _ = diag_values(diags)
    assert st.level == b'\x01' and 'old path kept' in st.message
    assert h.node.params.value.waypoints_ned == old


def test_new_waypoints_mid_mission_restart_at_the_first_leg(h):
    odom = h.publisher(Odometry, '/odom')
    done = h.listen(Bool, '/mission_complete', LATCHED)
    assert h.wait_matched(odom)
    odom.publish(fill_odometry(Odometry(), 0, 98.0, 1.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: h.node.state.leg == 1)
    send(h, [(0.0, 0.0), (0.0, 50.0), (40.0, 50.0)])
    assert h.spin_until(lambda: h.node.state.leg == 0 and h.node.path.length == 90.0)
    odom.publish(fill_odometry(Odometry(), 100_000_000, 1.0, 20.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: h.node.state.theta == pytest.approx(20.0))
    assert h.spin_until(lambda: done) and done[-1].data is False


def test_current_estimate_in_map_enu(h):
    odom = h.publisher(Odometry, '/odom')
    log = h.publisher(Float64, '/speed_through_water')
    est = h.listen(Vector3Stamped, '/current_estimate')
    assert h.wait_matched(odom) and h.wait_matched(log)
    # Heading north at 0.41 m/s through the water, 0.1 m/s over ground to the east (sway to
    # starboard): a current toward east, ENU +x.
    for k in range(21):
        log.publish(Float64(data=0.41))
        h.spin_for(0.01)
        odom.publish(fill_odometry(Odometry(), k * 1_000_000_000, float(k), 0.0, 0.0, 0.41,
                                   0.1, 0.0))
        h.spin_until(lambda: len(est) > k, 1.0)
    assert len(est) == 21 and est[-1].header.frame_id == 'map'
    assert (est[0].vector.x, est[0].vector.y) == (0.0, 0.0)
    # 20 s at tau = 10 s: 0.1 (1 - exp(-2)) = 0.0865 m/s toward east.
    assert est[-1].vector.x == pytest.approx(0.0865, abs=1e-3)
    assert est[-1].vector.y == pytest.approx(0.0, abs=1e-9)
    assert (est[-1].header.stamp.sec, est[-1].header.stamp.nanosec) == (20, 0)


def test_waypoint_passed_far_off_the_path_fails_the_mission(h):
    odom = h.publisher(Odometry, '/odom')
    failed = h.listen(String, '/mission_failed', LATCHED)
    done = h.listen(Bool, '/mission_complete', LATCHED)
    diags = h.listen(DiagnosticArray, '/diagnostics')
    assert h.wait_matched(odom)
    odom.publish(fill_odometry(Odometry(), 0, 50.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    odom.publish(fill_odometry(Odometry(), 100_000_000, 101.0, -30.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: failed and failed[-1].data)
    assert failed[-1].data == 'passed waypoint 2 at 30 m off the path'
    assert h.spin_until(lambda: diags and diag_values(diags)[0].level == b'\x02')
    st, vals = diag_values(diags)
    assert st.message == 'mission failed: passed waypoint 2 at 30 m off the path'
    assert vals[K.FAILURE] == failed[-1].data and vals[K.LEG] == '1'
    assert h.spin_until(lambda: done) and not done[-1].data


def test_new_waypoints_clear_a_failure(h):
    odom = h.publisher(Odometry, '/odom')
    failed = h.listen(String, '/mission_failed', LATCHED)
    assert h.wait_matched(odom)
    odom.publish(fill_odometry(Odometry(), 0, 101.0, -30.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: failed and failed[-1].data)
    send(h, [(0.0, 0.0), (0.0, 50.0)])
    assert h.spin_until(lambda: failed[-1].data == '' and not h.node.state.failure)


def test_heading_loops_are_a_warning_on_diagnostics(h):
    odom = h.publisher(Odometry, '/odom')
    diags = h.listen(DiagnosticArray, '/diagnostics')
    assert h.wait_matched(odom)
    # On leg 1, turning clockwise through 370 deg in 10 deg steps.
    for k in range(38):
        psi = math.radians(10.0 * k)
        odom.publish(fill_odometry(Odometry(), k * 100_000_000, 50.0, 0.0, psi, 0.4, 0.0, 0.0))
        h.spin_until(lambda: h.node.cstate.loops.psi == pytest.approx(wrap_to_pi(psi)), 1.0)
    assert h.spin_until(lambda: diags and diag_values(diags)[1].get(K.HEADING_LOOPS) == '1')
    st, vals = diag_values(diags)
    assert st.level == b'\x01' and '1 heading loop(s) on this leg' in st.message
    assert vals[K.LEG_HEADING_LOOPS] == '1'
