"""
vf_guidance node: the time-varying vector-field law, eqs. (6), (13) and (43), or a baseline.

Subscribes
    ``/odom`` (nav_msgs/Odometry): pose in ``map`` (ENU), velocity over ground in ``base_link``.
    ``/path_reference`` (geometry_msgs/PoseStamped): path-tangential frame, same stamp.
Publishes
    ``/heading_ref`` (std_msgs/Float64): desired heading psi_d of eq. (43) as an ENU yaw
    [rad], counter-clockwise from East, in [-pi, pi).
    ``/cross_track_error`` (std_msgs/Float64): y_e of eq. (6) [m], positive when the ship is
    to starboard of the path.
    ``/diagnostics``: guidance_law, y_e, theta(t, y_e), beta, chi_d, stale or dropped
    inputs, and a note when the law changed at run time.

Each path reference is paired with the odometry of the same stamp, whatever order they arrive
in, so that the law uses one consistent instant. NaN inputs are dropped; when odometry is older
than ``odom_timeout`` (sim time) no heading reference is published (the autopilot then holds
the rudder amidships) and /diagnostics says so; output resumes when good input returns.

The law (``guidance_law``) and its parameters are ROS parameters (see
:class:`vf_guidance.guidance.GuidanceParams`). The law's state (ILOS integral, ALOS estimate,
crab-angle filter) lives here between evaluations; a run-time change of ``guidance_law`` or
``crab_source`` restarts it from zero and says so on /diagnostics.
"""

from dataclasses import dataclass
from typing import Any

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock
from rclpy.node import Node
from std_msgs.msg import Float64

from ship_common.node_support import (Diagnostics, fast_publisher, fast_subscription, OK,
                                      ParamBinding, run_node, STEADY, WARN)
from ship_common.params import param, validate_fields
from ship_common.ros_conversions import (heading_to_topic, Measurement, odometry_to_measurement,
                                         path_reference_to_ned, PathPose)
from vf_guidance.guidance import (check_theta, guidance, GuidanceParams,
                                  initial_guidance_state)

KEEP = 50  # unpaired messages kept per input


@dataclass(frozen=True)
class GuidanceNodeSettings:
    """Node-level settings of vf_guidance."""

    odom_timeout: float = param(1.0, 'Odometry older than this (sim time) is stale', 's',
                                0.0, 3600.0, low_open=True)

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)


class GuidanceNode(Node):
    """Thin node around :func:`vf_guidance.guidance.guidance`."""

    def __init__(self, **kwargs: Any) -> None:
        """Create the node; ``kwargs`` go to rclpy's Node (context, parameter_overrides)."""
        super().__init__('vf_guidance', **kwargs)
        self.settings = ParamBinding(self, GuidanceNodeSettings)
        self.params = ParamBinding(self, GuidanceParams, on_change=self.on_params,
                                   check=lambda p: check_theta(p.theta()))
        self.law_state = initial_guidance_state()
        self.law_t: float | None = None   # stamp of the last evaluation [s]
        self.odom: dict[int, Measurement] = {}
        self.refs: dict[int, PathPose] = {}
        self.last_odom_stamp: float | None = None
        self.dropped = 0
        self.stale = False
        self.pub_heading = fast_publisher(self, Float64, '/heading_ref')
        self.pub_cte = fast_publisher(self, Float64, '/cross_track_error')
        self.diag = Diagnostics(self, 'vf_guidance: law')
        fast_subscription(self, Odometry, '/odom', self.on_odom)
        fast_subscription(self, PoseStamped, '/path_reference', self.on_ref)
        self.create_timer(0.1, self.check_stale, clock=Clock(clock_type=STEADY))
        self.diag.set(OK, 'waiting for /odom and /path_reference',
                      guidance_law=self.params.value.guidance_law)
        self.get_logger().info('guidance law: %s' % self.params.value.guidance_law)
        self.active = (self.params.value.guidance_law, self.params.value.crab_source)

    def on_params(self, new: GuidanceParams) -> None:
        """Restart the law's state when the law or the crab-angle source changed."""
        active = (new.guidance_law, new.crab_source)
        if active == self.active:
            return
        what = 'guidance law %s -> %s, crab source %s -> %s: state reset' % (
            self.active[0], active[0], self.active[1], active[1])
        self.active = active
        self.law_state = initial_guidance_state()
        self.law_t = None
        self.get_logger().info(what)
        self.diag.set(OK, what, guidance_law=new.guidance_law, law_change=what)
        self.diag.publish()

    def on_odom(self, msg: Odometry) -> None:
        """Store the odometry for pairing; compute if its path reference is already here."""
        m = odometry_to_measurement(msg)
        if not m.finite():
            self._drop('non-finite odometry')
            return
        self.last_odom_stamp = m.t
        self.odom[m.stamp_ns] = m
        self._trim(self.odom)
        if m.stamp_ns in self.refs:
            self._compute(m, self.refs.pop(m.stamp_ns))

    def on_ref(self, msg: PoseStamped) -> None:
        """Store the path reference for pairing; compute if its odometry is already here."""
        ref = path_reference_to_ned(msg)
        if not ref.finite():
            self._drop('non-finite path reference')
            return
        m = self.odom.pop(ref.stamp_ns, None)
        if m is None:
            self.refs[ref.stamp_ns] = ref
            self._trim(self.refs)
        else:
            self._compute(m, ref)

    def _trim(self, store: dict) -> None:
        while len(store) > KEEP:
            store.pop(next(iter(store)))

    def _drop(self, what: str) -> None:
        self.dropped += 1
        self.diag.set(WARN, 'dropped %s' % what, dropped_messages=self.dropped)
        self.get_logger().warn('dropped %s (%d so far)' % (what, self.dropped),
                               throttle_duration_sec=5.0)

    def _compute(self, m: Measurement, ref: PathPose) -> None:
        if self._is_stale(m.t):
            return
        dt = 0.0 if self.law_t is None else max(m.t - self.law_t, 0.0)
        out, self.law_state = guidance(m.x, m.y, m.u, m.v, ref.x_p, ref.y_p, ref.gamma_p,
                                       self.law_state, self.params.value, dt)
        self.law_t = m.t
        self.pub_cte.publish(Float64(data=float(out.y_e)))
        self.pub_heading.publish(Float64(data=float(heading_to_topic(out.psi_d))))
        if self.stale:
            self.get_logger().info('odometry is fresh again: heading reference resumed')
            self.stale = False
        self.diag.set(OK, 'guiding', guidance_law=self.params.value.guidance_law,
                      y_e_m=out.y_e, theta=out.theta, beta_rad=out.beta, chi_d_rad=out.chi_d,
                      psi_d_rad=out.psi_d, dropped_messages=self.dropped)

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _is_stale(self, stamp: float | None) -> bool:
        return stamp is None or self._now() - stamp > self.settings.value.odom_timeout

    def check_stale(self) -> None:
        """Report stale odometry (in sim time) once the clock has moved past the timeout."""
        if self.last_odom_stamp is None or not self._is_stale(self.last_odom_stamp):
            return
        if not self.stale:
            self.get_logger().warn('odometry stale (> %.2f s): no heading reference'
                                   % self.settings.value.odom_timeout)
            self.stale = True
        self.diag.set(WARN, 'stale odometry: no heading reference',
                      odom_age_s=self._now() - self.last_odom_stamp)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run vf_guidance guidance_node``."""
    return run_node(GuidanceNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
