"""Shared fixture of the waypoint manager's node tests: the node on an L-shaped path."""

import pytest
from rclpy.parameter import Parameter

from ship_testing.node_harness import RosHarness
from waypoint_manager.node import WaypointManagerNode

#: (0, 0) -> (100 N, 0) -> (100 N, 100 E), R = 5 m.
L_PATH = [Parameter('waypoints_ned', value=[0.0, 0.0, 100.0, 0.0, 100.0, 100.0]),
          Parameter('acceptance_radius', value=5.0)]


@pytest.fixture
def h():
    """Yield a RosHarness with the waypoint manager on L_PATH."""
    harness = RosHarness(WaypointManagerNode, L_PATH)
    yield harness
    harness.close()
