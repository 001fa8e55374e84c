"""live_view's latched MarkerArray and scene geometry (in-process, the server on a free port)."""

import math

import pytest
from nav_msgs.msg import Path
from rclpy.parameter import Parameter
from visualization_msgs.msg import Marker, MarkerArray

from ship_bringup.live_view import circle, hull_outline, LiveView, waypoints_enu
from ship_ros.node_support import LATCHED
from ship_ros.ros_conversions import fill_path
from ship_mission.suite_config import load_config
from ship_testing.node_harness import RosHarness


def test_geometry_of_the_scene():
    assert waypoints_enu((40.0, 20.0, 120.0, 25.0)) == [(20.0, 40.0), (25.0, 120.0)]
    pts = circle(1.0, 2.0, 3.0, n=4)
    assert pts[0] == pytest.approx((4.0, 2.0)) and pts[1] == pytest.approx((1.0, 5.0))
    assert pts[-1] == pytest.approx(pts[0])                     # closed
    bow = hull_outline(10.0, 20.0, math.pi / 2, 8.0, 2.0)
    assert bow[0] == pytest.approx((10.0, 24.0))                # bow ahead, yaw 90 deg: north
    assert bow[-1] == bow[0]


def test_markers_of_the_path_and_the_waypoints_with_their_circles():
    cfg = load_config('paper_straight')
    with RosHarness(lambda **kw: LiveView('paper_straight', **kw),
                    [Parameter('port', value=0)]) as h:
        got = h.listen(MarkerArray, '/path_markers', LATCHED)
        assert h.spin_until(lambda: got, 30.0)
        wps = waypoints_enu(cfg.waypoints.waypoints_ned)
        first = got[-1].markers
        spheres = [m for m in first if m.ns == 'waypoints']
        rings = [m for m in first if m.ns == 'acceptance']
        assert [(m.pose.position.x, m.pose.position.y) for m in spheres] == wps
        assert len(rings) == len(wps) and all(m.type == Marker.LINE_STRIP for m in rings)
        r = cfg.waypoints.acceptance_radius
        x0, y0 = wps[0]
        assert all(math.hypot(p.x - x0, p.y - y0) == pytest.approx(r) for p in rings[0].points)
        assert all(m.header.frame_id == 'map' for m in first)
        # /path arrives: the path line joins the markers.
        pub = h.publisher(Path, '/path', LATCHED)
        assert h.wait_matched(pub)
        pub.publish(fill_path(Path(), [(0.0, 0.0), (100.0, 0.0)], 'map', 0))
        assert h.spin_until(lambda: any(m.ns == 'path' for m in got[-1].markers), 30.0)
        line = [m for m in got[-1].markers if m.ns == 'path'][0]
        assert len(line.points) == 2
