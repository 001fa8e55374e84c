"""
vf_guidance node: the time-varying vector-field law, eqs. (6), (13) and (43), or a baseline.

Subscribes (relative names: ``-r __ns:=/NS`` moves them to ``/NS/...``)
    ``/odom`` (nav_msgs/Odometry): pose in ``map`` (ENU), velocity over ground in ``base_link``;
    reliable or best effort as ``odom_reliability`` says (``auto``: ship_ros.qos_watch).
    ``/path_reference`` (geometry_msgs/PoseStamped): path-tangential frame, same stamp.
Publishes
    ``/heading_ref`` (std_msgs/Float64): desired heading psi_d of eq. (43) as an ENU yaw
    [rad], counter-clockwise from East, in [-pi, pi).
    ``/cross_track_error`` (std_msgs/Float64): y_e of eq. (6) [m], positive when the ship is
    to starboard of the path.
    ``/diagnostics``: guidance_law, y_e, theta(t, y_e), beta, chi_d, stale or dropped
    inputs, and a note when the law changed at run time.

Each path reference is paired with the odometry of the same stamp, whatever order they arrive
in, so that the law uses one consistent instant. Inputs that no core can use are dropped and
counted on /diagnostics with the reason (:mod:`ship_ros.ros_conversions`: NaN, a zero
quaternion, a position beyond 1e7 m; a non-unit quaternion is normalised and counted), and so
is odometry whose stamp goes backwards or jumps more than ``max_step`` ahead of the last
accepted one, or lies far ahead of the node clock (:mod:`ship_common.stamp_guard`: a refused
stamp never becomes the reference; ``refused_stamps`` on /diagnostics, with the last
reason); a non-finite result of the law is never published. When odometry is older than
``odom_timeout`` (sim time, judged from the odometry stamps as
:class:`ship_common.inputs.DataClock` reads them, so that /clock may be sparse) no heading
reference is published (the autopilot then holds the rudder amidships) and /diagnostics says
so; output resumes when good input returns.

The law (``guidance_law``) and its parameters are ROS parameters (see
:class:`vf_guidance.guidance.GuidanceParams`). The law's state (ILOS integral, ALOS estimate,
crab-angle filter) lives here between evaluations; a run-time change of ``guidance_law``
restarts the new law's own state from zero (the crab-angle filter is kept unless
``crab_source`` changed too). Any run-time change of these parameters is bumpless
(:mod:`vf_guidance.transition`): the first heading command after it is the one the old set-up
gives, and the difference to the new one ramps out over ``change_ramp_time``; /diagnostics
says so (``law_change``, ``ramp_offset_deg``, ``ramp_remaining_s``). Across a gap (a pause, a
stale period, an odometry outage: a step since the last evaluation longer than
``max_integration_step``) the state is frozen, not integrated over the gap (the gap rule of
:mod:`vf_guidance.guidance`).

Services (std_srvs/Trigger) ``~/pause`` and ``~/resume`` (``/vf_guidance/pause``,
``/vf_guidance/resume``): paused, no heading reference is published, the latched
``/guidance_paused`` (std_msgs/Bool) is true, and the autopilot holds the rudder amidships at
once (it listens to /guidance_paused, so it need not wait for its input timeout). The services
keep 1000 requests (``ship_ros.node_support.SERVICE_QOS``), so each request of a burst is
answered. It is a managed node (ship_ros.lifecycle): inactive, it behaves as paused.
"""

import math
from typing import Any

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock
from std_msgs.msg import Bool, Float64
from std_srvs.srv import Trigger

from ship_common.inputs import DataClock, is_stale, StampPairer
from ship_ros.lifecycle import ManagedNode
from ship_ros.node_support import (Diagnostics, fast_publisher, fast_subscription, LATCHED,
                                   OK, ParamBinding, run_node, SERVICE_QOS, STEADY, WARN)
from ship_ros.qos_watch import QosWatch
from ship_ros.ros_conversions import (float64_msg, heading_to_topic, Measurement,
                                      MessageRefused, odometry_to_measurement,
                                      path_reference_to_ned, PathPose,
                                      quaternion_normalised)
from ship_common.stamp_guard import StampGuard
from vf_guidance.guidance import check_theta, GuidanceParams, initial_guidance_state
from vf_guidance.settings import GuidanceNodeSettings
from vf_guidance.transition import Before, bumpless_guidance, NO_TRANSITION


class GuidanceNode(ManagedNode):
    """Thin node around :func:`vf_guidance.guidance.guidance` (a managed node)."""

    def __init__(self, **kwargs: Any) -> None:
        """Create the node; ``kwargs`` go to rclpy's Node (context, parameter_overrides)."""
        super().__init__('vf_guidance', **kwargs)

    def setup(self) -> None:
        """Declare and validate the parameters; create the endpoints (lifecycle configure)."""
        self.settings = ParamBinding(
            self, GuidanceNodeSettings,
            on_change=lambda st: setattr(self.stamps, 'max_step', st.max_step))
        self.stamps = StampGuard(self.settings.value.max_step)
        self.normalised = 0
        self.refused_stamps = 0
        self.params = ParamBinding(self, GuidanceParams, on_change=self.on_params,
                                   check=lambda p: check_theta(p.theta()))
        self.law_state = initial_guidance_state()
        self.law_t: float | None = None   # stamp of the last evaluation [s]
        self.last_params = self.params.value   # the parameters of the last evaluation
        self.before: Before | None = None      # their set-up, once they changed since
        self.ramp = NO_TRANSITION              # the heading ramp after a change
        self.pairs: StampPairer[Measurement, PathPose] = StampPairer(keep=50)
        self.clock = DataClock()      # .stamp: the newest accepted odometry stamp [s]
        self.dropped = 0
        self.stale = False
        self.pub_heading = fast_publisher(self, Float64, 'heading_ref')
        self.pub_cte = fast_publisher(self, Float64, 'cross_track_error')
        self.diag = Diagnostics(self, 'vf_guidance: law')
        self.qos = QosWatch(self, self.diag)
        self.qos.sensor_subscription(Odometry, 'odom', self.on_odom,
                                     self.settings.value.odom_reliability)
        fast_subscription(self, PoseStamped, 'path_reference', self.on_ref)
        self.create_timer(0.1, self.check_stale, clock=Clock(clock_type=STEADY))
        self.diag.set(OK, 'waiting for /odom and /path_reference',
                      guidance_law=self.params.value.guidance_law)
        self.get_logger().info('guidance law: %s' % self.params.value.guidance_law)
        self.active_law = (self.params.value.guidance_law, self.params.value.crab_source)
        self.paused = False
        self.pub_paused = self.create_publisher(Bool, 'guidance_paused', LATCHED)
        # Published from activation on (false, unless ~/pause said otherwise), so that a managed
        # start leaves the same single message on the latched topic as an unmanaged one.
        self.paused_sent: bool | None = None
        self.create_service(Trigger, '~/pause', lambda req, res: self._set_paused(True, res),
                            qos_profile=SERVICE_QOS)
        self.create_service(Trigger, '~/resume', lambda req, res: self._set_paused(False, res),
                            qos_profile=SERVICE_QOS)

    def _set_paused(self, paused: bool, res: Trigger.Response) -> Trigger.Response:
        """Pause or resume the heading reference; answer the Trigger service."""
        reason = self.refuse_if_locked('~/pause' if paused else '~/resume')
        if reason:
            res.success, res.message = False, reason
            return res
        was, self.paused = self.paused, paused
        self._publish_paused(paused or not self.active)
        res.success = True
        res.message = ('%s: %s' % ('already' if was == paused else 'now',
                                   'paused, no heading reference (autopilot holds rudder '
                                   'amidships)' if paused else 'guiding'))
        self.get_logger().info('guidance %s' % res.message)
        if paused:
            self.diag.set(WARN, 'paused: no heading reference', paused='true')
        else:
            self.diag.set(OK, 'resumed: waiting for input', paused='false')
        self.diag.publish()
        return res

    def on_active(self) -> None:
        """Activated: the heading reference resumes (unless paused by ~/pause)."""
        self._publish_paused(self.paused)

    def _publish_paused(self, paused: bool) -> None:
        """Publish the latched /guidance_paused when it changes."""
        if paused != self.paused_sent:
            self.pub_paused.publish(Bool(data=paused))
            self.paused_sent = paused

    def on_inactive(self) -> None:
        """Deactivated: no heading reference; /guidance_paused true (rudder amidships)."""
        self._publish_paused(True)
        self.diag.set(WARN, 'inactive (lifecycle): no heading reference')
        self.diag.publish()

    def on_params(self, new: GuidanceParams) -> None:
        """Take a run-time change bumplessly: keep the old set-up for the next evaluation."""
        if self.law_t is not None and self.before is None:
            self.before = Before(self.last_params, self.law_state)
        active = (new.guidance_law, new.crab_source)
        old_law, old_crab = self.active_law
        if active != self.active_law:
            fresh = initial_guidance_state()
            if new.crab_source == old_crab:
                s = self.law_state
                fresh = fresh._replace(u_f=s.u_f, v_f=s.v_f, gamma_prev=s.gamma_prev)
            self.law_state = fresh
            self.law_t = None      # the new law's states start with a step of 0
            self.active_law = active
        what = 'guidance law %s -> %s, crab source %s -> %s' % (
            old_law, active[0], old_crab, active[1])
        if self.before is not None:
            what += ': heading command ramped from the old set-up over %g s' % (
                self.settings.value.change_ramp_time)
        self.get_logger().info(what)
        self.diag.set(OK, what, guidance_law=new.guidance_law, law_change=what)
        self.diag.publish()

    def on_odom(self, msg: Odometry) -> None:
        """Store the odometry for pairing; compute if its path reference is already here."""
        try:
            m = odometry_to_measurement(msg)
        except MessageRefused as exc:
            self._drop('odometry: %s' % exc.reason)
            return
        step = self.stamps.check(m.t, self.get_clock().now().nanoseconds * 1e-9)
        if not step.ok:
            self.refused_stamps += 1
            self.diag.set(WARN, self.diag.message, refused_stamps=self.refused_stamps,
                          last_refused_stamp=step.reason)
            self._drop('odometry: %s' % step.reason)
            return
        self._count_normalised(m.q_norm)
        self.clock.saw(m.t)
        ref = self.pairs.add_a(m.stamp_ns, m)
        if ref is not None:
            self._compute(m, ref)

    def on_ref(self, msg: PoseStamped) -> None:
        """Store the path reference for pairing; compute if its odometry is already here."""
        try:
            ref = path_reference_to_ned(msg)
        except MessageRefused as exc:
            self._drop('path reference: %s' % exc.reason)
            return
        if not ref.finite():
            self._drop('path reference: non-finite')
            return
        self._count_normalised(ref.q_norm)
        m = self.pairs.add_b(ref.stamp_ns, ref)
        if m is not None:
            self._compute(m, ref)

    def _count_normalised(self, q_norm: float) -> None:
        if quaternion_normalised(q_norm):
            self.normalised += 1
            self.diag.set(self.diag.level, self.diag.message,
                          normalised_quaternions=self.normalised)
            self.get_logger().warn('normalised a quaternion of norm %.6g (%d so far)'
                                   % (q_norm, self.normalised), throttle_duration_sec=5.0)

    def _drop(self, what: str) -> None:
        self.dropped += 1
        self.diag.set(WARN, 'dropped %s' % what, dropped_messages=self.dropped)
        self.get_logger().warn('dropped %s (%d so far)' % (what, self.dropped),
                               throttle_duration_sec=5.0)

    def _compute(self, m: Measurement, ref: PathPose) -> None:
        if self.paused or not self.active or self._is_stale(m.t):
            return
        dt = 0.0 if self.law_t is None else max(m.t - self.law_t, 0.0)
        params = self.params.value
        out, law_state, ramp = bumpless_guidance(
            m.x, m.y, m.u, m.v, ref.x_p, ref.y_p, ref.gamma_p, self.law_state, params, dt,
            self.ramp, self.settings.value.change_ramp_time, self.before, psi=m.psi, r=m.r)
        psi_d = heading_to_topic(out.psi_d)
        if not (math.isfinite(out.y_e) and math.isfinite(psi_d)):
            self._drop('result of the law: y_e = %r, psi_d = %r' % (out.y_e, psi_d))
            return
        if self.before is not None:
            self.diag.set(OK, self.diag.message, ramp_offset_deg=math.degrees(ramp.offset))
        self.law_state, self.law_t, self.ramp = law_state, m.t, ramp
        self.last_params, self.before = params, None
        self.pub_cte.publish(float64_msg(out.y_e))
        self.pub_heading.publish(float64_msg(psi_d))
        if self.stale:
            self.get_logger().info('odometry is fresh again: heading reference resumed')
            self.stale = False
        self.diag.set(OK, 'guiding', guidance_law=self.params.value.guidance_law,
                      y_e_m=out.y_e, theta=out.theta if math.isfinite(out.theta) else 'n/a',
                      beta_rad=out.beta, chi_d_rad=out.chi_d,
                      psi_d_rad=out.psi_d, dropped_messages=self.dropped,
                      ramp_remaining_s=ramp.remaining)

    def _now(self) -> float:
        return self.clock.now(self.get_clock().now().nanoseconds * 1e-9)

    def _is_stale(self, stamp: float | None) -> bool:
        return is_stale(stamp, self._now(), self.settings.value.odom_timeout)

    def check_stale(self) -> None:
        """Report stale odometry (in sim time) once the clock has moved past the timeout."""
        if self.clock.stamp is None or not self._is_stale(self.clock.stamp):
            return
        if not self.stale:
            self.get_logger().warn('odometry stale (> %.2f s): no heading reference'
                                   % self.settings.value.odom_timeout)
            self.stale = True
        self.diag.set(WARN, 'stale odometry: no heading reference',
                      odom_age_s=self._now() - self.clock.stamp)


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run vf_guidance guidance_node``."""
    return run_node(GuidanceNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
