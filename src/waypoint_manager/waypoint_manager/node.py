"""
waypoint_manager node: the path and the ship's place on it.

Subscribes
    ``/odom`` (nav_msgs/Odometry): pose in ``map`` (ENU), from ship_sim.
Publishes
    ``/path`` (nav_msgs/Path, transient local): the planned path in ``map``, sampled every
    ``path_sample_step`` m, for late joiners and displays; at most ``path_max_points`` points
    (a finer step is coarsened to fit, and the node says so in its log and on /diagnostics).
    ``/path_reference`` (geometry_msgs/PoseStamped): for each odometry message, the origin
    (x_p(theta*), y_p(theta*)) of the path-tangential frame and its orientation gamma_p, in
    ``map`` (ENU yaw); stamp = the stamp of the odometry it answers.
    ``/mission_complete`` (std_msgs/Bool, transient local): true once the last waypoint is
    reached; published on change.
    ``/diagnostics``: active leg, progress, theta*, switching rule, dropped messages.

Odometry no core can use (NaN or inf, a zero quaternion, a position beyond 1e7 m; see
:mod:`ship_common.ros_conversions`) is dropped (no reference is published for it) and counted
on /diagnostics with the reason.
"""

from dataclasses import dataclass
from typing import Any

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path as PathMsg
from rclpy.node import Node
from std_msgs.msg import Bool

from ship_common.node_support import (Diagnostics, fast_publisher, fast_subscription, LATCHED, OK,
                                      ParamBinding, run_node, WARN)
from ship_common.params import param, validate_fields
from ship_common.ros_conversions import (fill_path, fill_path_reference, MessageRefused,
                                         odometry_to_measurement)
from waypoint_manager.path import make_path, PathParams, PathState, sample_step_within


@dataclass(frozen=True)
class WaypointNodeSettings:
    """Node-level settings of waypoint_manager."""

    path_sample_step: float = param(0.5, 'Spacing of the points published on /path', 'm',
                                    0.0, 100.0, low_open=True)
    path_max_points: int = param(20000, 'Most points on /path (about 1 MB); a finer '
                                 'path_sample_step is coarsened to fit', '1', 100, 1_000_000)
    frame_id: str = param('map', 'World frame of /path and /path_reference (ENU)')

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)


class WaypointManagerNode(Node):
    """Thin node around :mod:`waypoint_manager.path`."""

    def __init__(self, **kwargs: Any) -> None:
        """Create the node; ``kwargs`` go to rclpy's Node (context, parameter_overrides)."""
        super().__init__('waypoint_manager', **kwargs)
        self.settings = ParamBinding(self, WaypointNodeSettings,
                                     on_change=lambda _s: self._publish_path())
        self.params = ParamBinding(self, PathParams, on_change=self._new_path)
        self.path = make_path(self.params.value)
        self.state = PathState()
        self.dropped = 0
        self.last_leg = -1
        self.pub_ref = fast_publisher(self, PoseStamped, '/path_reference')
        self.pub_path = self.create_publisher(PathMsg, '/path', LATCHED)
        self.pub_done = self.create_publisher(Bool, '/mission_complete', LATCHED)
        self.diag = Diagnostics(self, 'waypoint_manager: path')
        fast_subscription(self, Odometry, '/odom', self.on_odom)
        self._publish_path()
        self.pub_done.publish(Bool(data=False))
        self.diag.set(OK, 'waiting for /odom', legs=self._n_legs(),
                      path_length_m=self.path.length, path_type=self.params.value.path_type)

    def _n_legs(self) -> int:
        return len(self.params.value.waypoints_ned) // 2 - 1

    def _new_path(self, params: PathParams) -> None:
        self.path = make_path(params)
        self.state = PathState()
        self.last_leg = -1
        self.get_logger().info('new path: %s, %d legs, %.1f m; restarting at leg 1'
                               % (params.path_type, self._n_legs(), self.path.length))
        self._publish_path()
        self.pub_done.publish(Bool(data=False))

    def _publish_path(self) -> None:
        s = self.settings.value
        n_wps = len(self.params.value.waypoints_ned) // 2
        step = sample_step_within(self.path.length, n_wps, s.path_sample_step,
                                  s.path_max_points)
        if step != s.path_sample_step:
            self.get_logger().warn(
                'path_sample_step = %g m would put about %.3g points on /path, more than '
                'path_max_points = %d: sampling every %.6g m instead'
                % (s.path_sample_step, self.path.length / s.path_sample_step,
                   s.path_max_points, step))
        self.diag.set(self.diag.level, self.diag.message, path_sample_step_m=step)
        msg = fill_path(PathMsg(), self.path.sample(step), s.frame_id)
        msg.header.stamp = self.get_clock().now().to_msg()
        self.pub_path.publish(msg)

    def on_odom(self, msg: Odometry) -> None:
        """Answer each odometry message with the path reference of the same stamp."""
        try:
            m = odometry_to_measurement(msg)
        except MessageRefused as exc:
            self.dropped += 1
            self.diag.set(WARN, 'dropped odometry: %s' % exc.reason,
                          dropped_messages=self.dropped)
            self.get_logger().warn('dropped odometry: %s (%d so far)'
                                   % (exc.reason, self.dropped), throttle_duration_sec=5.0)
            return
        was_complete = self.state.complete
        ref, self.state = self.path.query(m.x, m.y, self.state)
        self.pub_ref.publish(fill_path_reference(PoseStamped(), m.stamp_ns, ref.x_p, ref.y_p,
                                                 ref.gamma_p, self.settings.value.frame_id))
        self.diag.set(OK, 'mission complete' if ref.complete else 'following leg %d of %d'
                      % (ref.leg + 1, self._n_legs()),
                      leg=ref.leg + 1, legs=self._n_legs(), progress=ref.progress,
                      theta_m=ref.theta, mission_complete=str(ref.complete).lower(),
                      last_switch=ref.switched or '-', dropped_messages=self.dropped)
        if ref.leg != self.last_leg or ref.complete != was_complete:
            if ref.switched:
                self.get_logger().info('leg %d of %d (switched by %s) at t = %.1f s'
                                       % (ref.leg + 1, self._n_legs(), ref.switched, m.t))
            self.last_leg = ref.leg
            self.diag.publish()
        if ref.complete and not was_complete:
            self.get_logger().info('mission complete at t = %.1f s' % m.t)
            self.pub_done.publish(Bool(data=True))


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run waypoint_manager waypoint_manager_node``."""
    return run_node(WaypointManagerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
