"""
heading_autopilot node: the sliding-mode heading autopilot, eqs. (21)-(24).

Subscribes (relative names: ``-r __ns:=/NS`` moves them to ``/NS/...``)
    ``/odom`` (nav_msgs/Odometry): heading and yaw rate (ENU yaw, FLU angular z); reliable or
    best effort as ``odom_reliability`` says (``auto``: ship_ros.qos_watch).
    ``/heading_ref`` (std_msgs/Float64): desired heading, ENU yaw [rad].
Publishes
    ``/rudder_cmd`` (std_msgs/Float64): commanded rudder angle [rad], positive turns the ship to
    starboard, limited to +-delta_max (35 deg).
    ``/diagnostics``: sliding variable s, heading error, integral, saturation, stale inputs.

Each command pairs one fresh odometry message with one fresh heading reference, whichever
arrives second, so that in lockstep the command answers exactly the state it was computed for;
the step dt comes from odometry stamps. Safe output: when odometry or the heading reference is
NaN, or older than ``input_timeout`` (sim time, judged from the odometry stamps as
:class:`ship_common.inputs.DataClock` reads them, so that /clock may be sparse; /heading_ref has
no stamp, so its receive time on that clock is used), the node publishes 0.0 (rudder
amidships), says so on /diagnostics, and restarts the controller from the measured heading when
inputs return.
While ``/guidance_paused`` (std_msgs/Bool, transient local, from vf_guidance) is true it does
the same at once: rudder amidships for each odometry, 'safe output: guidance paused'. It is a
managed node (ship_ros.lifecycle): deactivated, it publishes rudder amidships at once and for
every odometry message until activated again.
Likewise for an odometry stamp that goes backwards or jumps more than ``max_step`` ahead
of the last accepted one, or lies far ahead of the node clock (:mod:`ship_common.stamp_guard`;
a refused stamp never becomes the reference, so equal stamps after it are refused too;
/diagnostics counts them, ``refused_stamps``, with the last reason): the reference filter
integrates over the step, so a bad stamp would ask it for an absurd number of substeps. A
pause or an outage therefore restarts the controller from the measured heading; the core's
own gap rule (``max_integration_step``, :mod:`heading_autopilot.smc`) freezes filter and
integral over any longer step it is given.
"""

import math
from typing import Any

from nav_msgs.msg import Odometry
from rclpy.clock import Clock
from std_msgs.msg import Bool, Float64

from heading_autopilot.settings import AutopilotNodeSettings
from heading_autopilot.smc import autopilot_step, AutopilotParams, AutopilotState
from ship_common.inputs import DataClock, FreshPair, InputWatchdog
from ship_ros.lifecycle import ManagedNode
from ship_ros.node_support import (Diagnostics, ERROR, fast_publisher, fast_subscription,
                                   LATCHED, OK, ParamBinding, run_node, STEADY, WARN)
from ship_ros.qos_watch import QosWatch
from ship_ros.ros_conversions import (float64_msg, heading_from_topic, Measurement,
                                      MessageRefused, odometry_to_measurement)
from ship_common.stamp_guard import StampGuard, step_since


ODOM, HEADING = 'odometry', 'heading reference'    # the inputs, as /diagnostics names them


class AutopilotNode(ManagedNode):
    """Thin node around :func:`heading_autopilot.smc.autopilot_step` (a managed node)."""

    def __init__(self, **kwargs: Any) -> None:
        """Create the node; ``kwargs`` go to rclpy's Node (context, parameter_overrides)."""
        super().__init__('heading_autopilot', **kwargs)

    def setup(self) -> None:
        """Declare and validate the parameters; create the endpoints (lifecycle configure)."""
        self.settings = ParamBinding(self, AutopilotNodeSettings, on_change=self._new_settings)
        self.stamps = StampGuard(self.settings.value.max_step)
        self.params = ParamBinding(self, AutopilotParams)
        self.state = AutopilotState()
        self.pair: FreshPair[Measurement, float] = FreshPair()   # odometry, heading [rad]
        self.clock = DataClock()
        self.watch = InputWatchdog((ODOM, HEADING))
        self.t_prev: float | None = None
        self.safe_reason = ''
        self.refused_stamps = 0
        self.pub = fast_publisher(self, Float64, 'rudder_cmd')
        self.diag = Diagnostics(self, 'heading_autopilot: SMC')
        self.qos = QosWatch(self, self.diag)
        self.qos.sensor_subscription(Odometry, 'odom', self.on_odom,
                                     self.settings.value.odom_reliability)
        fast_subscription(self, Float64, 'heading_ref', self.on_heading)
        self.guidance_paused = False
        self.create_subscription(Bool, 'guidance_paused', self.on_paused, LATCHED)
        self.create_timer(self.settings.value.safe_output_period, self.check_inputs,
                          clock=Clock(clock_type=STEADY))
        self.diag.set(OK, 'waiting for /odom and /heading_ref')

    def on_inactive(self) -> None:
        """Deactivated: rudder amidships now, and for every state until activated."""
        self.hold_safe('node inactive (lifecycle)')

    def _new_settings(self, settings: AutopilotNodeSettings) -> None:
        self.stamps.max_step = settings.max_step

    def _clock_now(self) -> float:
        """Return the node clock [s] (sim time from /clock, or the wall clock)."""
        return self.get_clock().now().nanoseconds * 1e-9

    def _now(self) -> float:
        return self.clock.now(self._clock_now())

    def on_paused(self, msg: Bool) -> None:
        """Guidance paused: hold the rudder amidships now; resumed: wait for its reference."""
        was, self.guidance_paused = self.guidance_paused, bool(msg.data)
        if not self.active:
            return      # inactive: amidships for each state already, nothing to publish now
        if self.guidance_paused:
            self.hold_safe('guidance paused')
        elif was:
            self.watch.fed(HEADING, self._now())   # its timeout counts from the resume

    def on_odom(self, msg: Odometry) -> None:
        """Take a fresh state; compute if a fresh heading reference is waiting."""
        try:
            m = odometry_to_measurement(msg)
        except MessageRefused as exc:
            self.hold_safe('odometry refused: %s' % exc.reason)
            return
        if not (math.isfinite(m.psi) and math.isfinite(m.r)):
            self.hold_safe('non-finite odometry')
            return
        step = self.stamps.check(m.t, self._clock_now())
        if not step.ok:
            self.refused_stamps += 1
            self.diag.set(WARN, self.diag.message, refused_stamps=self.refused_stamps,
                          last_refused_stamp=step.reason)
            self.hold_safe('odometry %s' % step.reason)
            return
        self.clock.saw(m.t)
        self.watch.fed(ODOM, m.t)
        if not self.active:
            self.hold_safe('node inactive (lifecycle)')   # one amidships command per state
            return
        if self.guidance_paused:
            self.hold_safe('guidance paused')   # one amidships command per state (lockstep)
            return
        pair = self.pair.put_a(m)
        if pair is not None:
            self._compute(*pair)

    def on_heading(self, msg: Float64) -> None:
        """Take a fresh heading reference; compute if a fresh state is waiting."""
        if not math.isfinite(msg.data):
            self.hold_safe('non-finite heading reference')
            return
        self.watch.fed(HEADING, self._now())
        if not self.active:
            return
        pair = self.pair.put_b(heading_from_topic(msg.data))
        if pair is not None:
            self._compute(*pair)

    def _compute(self, m: Measurement, heading: float) -> None:
        # Each odometry step is within max_step, but commands can skip states (a heading
        # missing for a while): bound the step since the last command with the same rule.
        step = step_since(self.t_prev, m.t, self.settings.value.max_step)
        if not step.ok:
            self.hold_safe('step since the last command refused: %s' % step.reason)
            return
        self.t_prev = m.t
        p = self.params.value
        try:
            out, self.state = autopilot_step(self.state, m.psi, m.r, heading, step.dt, p)
        except ValueError as exc:
            self.hold_safe('controller refused the step: %s' % exc, ERROR)
            return
        cmd = out.delta_c
        if not math.isfinite(cmd):
            self.hold_safe('non-finite command (controller reset)', ERROR)
            return
        if self.safe_reason:
            self.get_logger().info('inputs good again: control resumed (%s cleared)'
                                   % self.safe_reason)
            self.safe_reason = ''
        self.pub.publish(float64_msg(min(max(cmd, -p.delta_max), p.delta_max)))
        self.diag.set(WARN if out.saturated else OK,
                      'rudder saturated' if out.saturated else 'steering',
                      s=out.s, heading_error_rad=out.psi_tilde, psi_d_filtered_rad=out.psi_d,
                      r_d_rad_s=out.r_d, integral_rad_s=self.state.z, rudder_cmd_rad=cmd,
                      saturated=str(out.saturated).lower(), safe_output='false')

    def hold_safe(self, reason: str, level: bytes = WARN) -> None:
        """Publish rudder amidships, reset the controller, and report why (at ``level``)."""
        if reason != self.safe_reason:
            self.get_logger().warn('holding rudder amidships: %s' % reason)
        self.safe_reason = reason
        self.state = AutopilotState()
        self.t_prev = None      # the controller restarts: no step is integrated across
        self.pair.clear()
        self.pub.publish(float64_msg(0.0))
        self.diag.set(level, 'safe output: %s' % reason,
                      safe_output='true', rudder_cmd_rad=0.0)

    def check_inputs(self) -> None:
        """Hold the safe output while odometry or the heading reference is stale."""
        if self.guidance_paused or not self.active:
            return
        stale = self.watch.stale(self._now(), self.settings.value.input_timeout)
        if stale:
            self.hold_safe('stale %s' % stale[0])


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run heading_autopilot autopilot_node``."""
    return run_node(AutopilotNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
