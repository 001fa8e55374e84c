"""
ship_sim node: the simulated Esso Osaka; owns time.

Publishes
    ``/clock`` (rosgraph_msgs/Clock): sim time, whole multiples of ``control_period``, with
    the first state, then every ``clock_publish_period`` of sim time (0: with every state),
    and with the state a halt stops at. The nodes judge ages from message stamps
    (:class:`ship_common.inputs.DataClock`), so /clock only keeps their clocks (log and
    diagnostics stamps) within that period; every node that wakes for /clock costs CPU per
    message, which in lockstep bounds the suite's speed.
    ``/odom`` (nav_msgs/Odometry): pose in ``map`` (ENU), twist in ``base_link`` (FLU),
    velocity over ground, as the sensors deliver it (:mod:`ship_sim.sensors`: exact by
    default; noise, delay and GNSS dropouts with their keys), with the wave-induced motion
    (:mod:`ship_sim.waves`, off by default); pose and twist covariances (x, y, yaw; vx, vy,
    yaw rate) from the sensor model, zero when exact; header.stamp = sim time of the state.
    ``/ground_truth`` (nav_msgs/Odometry): the true motion /odom measures (the same as /odom
    when the sensors are exact), for the recorder and the metrics; no controller reads it.
    ``/rudder_angle`` (std_msgs/Float64): actual rudder angle after the servo [rad], positive
    turns the ship to starboard.
    ``/shaft_speed`` (std_msgs/Float64): propeller shaft speed set by the governor [rev/s].
    ``/speed_through_water`` (std_msgs/Float64): surge speed through the water u_r [m/s] of
    the state at t_k, as a ship's log measures it (the current observer's input).
    ``/tf`` (tf2_msgs/TFMessage): ``map -> base_link`` of the state at t_k, the pose /odom
    carries (ENU, stamp = sim time of the state); in a namespace the child frame is prefixed
    (``/v1``: ``v1/base_link``), ``map`` is shared (:func:`ship_ros.ros_conversions.frame_prefix`).
    With ``publish_fix`` the GNSS instead of /odom, each of the measured state, stamped with
    its time, at the datum of the scenario's ``/**`` section (ship_common.geodesy):
    ``/heading`` (sensor_msgs/Imu, the compass: orientation as ENU yaw, yaw rate),
    ``/fix_velocity`` (geometry_msgs/TwistWithCovarianceStamped, velocity over ground in
    ENU) and ``/fix`` (sensor_msgs/NavSatFix), in that order; the navsat_adapter turns them
    into /odom. The start gate then also waits for a /fix subscriber.
Also subscribes
    ``/mission_complete`` (std_msgs/Bool, transient local): with ``halt_on_mission_complete``
    the sim stops stepping at the final state.
    ``/mission_failed`` (std_msgs/String, transient local): likewise once it is not empty (a
    leg end passed off the path, an infeasible leg), as the in-process runner ends there.
    With ``time_limit`` it also halts at the first state at or past that sim time, where the
    in-process runner stops.
    ``/diagnostics``: mode, sim time, steps, lockstep timeouts, last command.
Subscribes
    ``/rudder_cmd`` (std_msgs/Float64): commanded rudder angle [rad], same sign. A non-finite
    command is taken as 0.0 (amidships) and reported.

Modes
    ``lockstep`` (default): publish the state at t_k, wait for the rudder command it caused,
    integrate to t_k+1, publish again: deterministic and as fast as the machine allows. It
    starts once ``/odom`` has ``lockstep_min_subscribers`` subscribers and ``/rudder_cmd`` a
    publisher (and, with ``wait_for_recorder``, once the recorder says ``/recorder_ready``:
    every per-step publisher, this node's included, has matched every subscription of its
    topic, as each reports on ``/step_matched``; so no first message is lost).
    Until the first command arrives it republishes the initial state every
    ``lockstep_timeout`` (wall) seconds. Afterwards a state is only ever stepped with its
    own command: a command missing for ``lockstep_timeout`` means a stalled node, so the
    sim warns, counts it (``lockstep_timeouts`` on /diagnostics) and goes on waiting.
    Stepping on with the last command would leave the chain one state behind for good (the
    late answer to state k would step state k+1), and republishing the state would make the
    chain answer it twice. A node that never answers ends the mission at run_mission's
    ``--stall-timeout``.
    ``realtime``: step on a wall-clock timer at ``control_period / real_time_factor`` with the
    latest command, as a real ship would.

Names are relative (``-r __ns:=/NS`` moves every topic, /clock too, to ``/NS/...``; the other
nodes' sim-time subscription is remapped with ``-r /clock:=/NS/clock``, as run_mission
--namespace does). ``sensor_reliability: best_effort`` publishes /odom and /speed_through_water
best effort, as a sensor driver with sensor-data QoS does (/ground_truth stays reliable: it is
the record of the truth, not a sensor). It is a managed node
(ship_ros.lifecycle): inactive, it does not step (the state holds) and its start gate waits.
"""

import math
import time
from typing import Any

from geometry_msgs.msg import TwistWithCovarianceStamped
from nav_msgs.msg import Odometry
from rclpy.clock import Clock
from rclpy.parameter import Parameter
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock as ClockMsg
from geometry_msgs.msg import TransformStamped
from sensor_msgs.msg import Imu, NavSatFix
from std_msgs.msg import Bool, Float64, String
from tf2_msgs.msg import TFMessage

from ship_ros.lifecycle import ManagedNode
from ship_ros.node_support import (Diagnostics, fast_publisher, fast_subscription, LATCHED, OK,
                                   ParamBinding, run_node, STEADY, STEP_DEPTH, WARN)
from ship_common.geodesy import Datum, gnss_from_state, NedState
from ship_common.params import ParameterError
from ship_ros.gnss_messages import fill_gnss
from ship_ros.qos_watch import QosWatch
from ship_ros.ros_conversions import (fill_clock, fill_odometry, fill_odometry_covariance,
                                      fill_transform, float64_msg, frame_prefix)
from ship_common.timeutil import seconds_to_ns, split_ns, to_seconds
from ship_sim.esso_osaka import advance, GovernorState, initial_state, ShipParams
from ship_sim.plants import make_plant
from ship_sim.sensors import Measured, SeaModel, SeaSampler, SensorParams
from ship_sim.settings import SimNodeSettings
from ship_sim.start_gate import (gate_step, GateInputs, GateSettings, GateState, RUNNING,
                                 WAITING, waiting_for)
from ship_sim.waves import WaveParams

#: Wall seconds between two log lines of a sim whose start gate is still waiting.
GATE_LOG_PERIOD = 5.0


class ShipSimNode(ManagedNode):
    """Thin node around the plant of :func:`ship_sim.plants.make_plant` (a managed node)."""

    def __init__(self, **kwargs: Any) -> None:
        """Create the node; ``kwargs`` go to rclpy's Node (context, parameter_overrides)."""
        super().__init__('ship_sim', **kwargs)

    def setup(self) -> None:
        """Declare and validate the parameters; create the endpoints (lifecycle configure)."""
        # The sim owns /clock: its own clock is wall time even when the scenario's shared
        # section sets use_sim_time for every node.
        self.set_parameters([Parameter('use_sim_time', value=False)])
        self.settings = ParamBinding(self, SimNodeSettings)
        self.params = ParamBinding(self, ShipParams, on_change=self._new_params)
        p = self.params.value
        self.plant = make_plant(p, p.u0)
        self.x = initial_state(p)
        self.gov = GovernorState()
        self.k = 0
        self.period_ns = seconds_to_ns(self.settings.value.control_period)
        self.sensors = ParamBinding(self, SensorParams)
        self.waves = ParamBinding(self, WaveParams)
        try:
            self.sea = SeaModel(self.sensors.value, self.waves.value, self.period_ns * 1e-9)
        except ValueError as exc:
            raise ParameterError('sensor_delay', str(exc)) from None
        self.sea_sampler = SeaSampler(self.sea, self.sensors.value.seed)
        self.obs: Measured | None = None
        self._measure()
        self.cmd = 0.0
        self.got_command = False
        self.bad_commands = 0
        self.timeouts = 0
        self.gate = GateState()          # waiting -> settling -> running (start_gate)
        self.gate_logged_at = -math.inf
        self.sent_at = 0.0
        self.clock_sent_ns: int | None = None   # sim time of the last /clock [ns]
        self.wall_start = 0.0
        sensor = QoSProfile(depth=STEP_DEPTH, reliability=ReliabilityPolicy.BEST_EFFORT
                            if self.settings.value.sensor_reliability == 'best_effort'
                            else ReliabilityPolicy.RELIABLE)
        self.pub_clock = fast_publisher(self, ClockMsg, 'clock')
        self.datum = ParamBinding(self, Datum)
        if self.settings.value.publish_fix:
            self.pub_gnss = (fast_publisher(self, NavSatFix, 'fix', sensor),
                             fast_publisher(self, Imu, 'heading', sensor),
                             fast_publisher(self, TwistWithCovarianceStamped, 'fix_velocity',
                                            sensor))
        else:
            self.pub_odom = fast_publisher(self, Odometry, 'odom', sensor)
        self.pub_truth = fast_publisher(self, Odometry, 'ground_truth')
        self.pub_rudder = fast_publisher(self, Float64, 'rudder_angle')
        self.pub_shaft = fast_publisher(self, Float64, 'shaft_speed')
        self.pub_log = fast_publisher(self, Float64, 'speed_through_water', sensor)
        self.pub_tf = fast_publisher(self, TFMessage, 'tf')
        self.base_frame = frame_prefix(self.get_namespace()) + self.settings.value.child_frame_id
        self.diag = Diagnostics(self, 'ship_sim: plant')
        self.qos = QosWatch(self, self.diag)
        fast_subscription(self, Float64, 'rudder_cmd', self.on_cmd)
        self.halted = False
        self.create_subscription(Bool, 'mission_complete', self.on_complete, LATCHED)
        self.create_subscription(String, 'mission_failed', self.on_failed, LATCHED)
        self.recorder_ready = False
        self.create_subscription(Bool, 'recorder_ready', self.on_recorder_ready, LATCHED)
        steady = Clock(clock_type=STEADY)
        s = self.settings.value
        if s.mode == 'lockstep':
            self.create_timer(0.02, self.lockstep_tick, clock=steady)
        else:
            self.create_timer(s.control_period / s.real_time_factor, self.realtime_tick,
                              clock=steady)
        self.diag.set(OK, 'waiting for the graph', mode=s.mode)

    def _new_params(self, p: ShipParams) -> None:
        self.plant = make_plant(p, self.params.value.u0)
        self.get_logger().info('plant parameters changed (current %.3f m/s toward %.1f deg)'
                               % (p.current_speed, p.current_direction_deg))

    @property
    def t_ns(self) -> int:
        """Sim time of the current state [ns]."""
        return self.k * self.period_ns

    def _measure(self) -> None:
        """Take the sensors' sample of the state at t_k (once per state: the draws)."""
        if not self.sea.active:
            return
        x = self.x
        self.obs = self.sea_sampler.sample(x.x, x.y, x.psi, *self.plant.over_ground(x), x.r)

    def publish_state(self) -> None:
        """
        Publish /odom, /clock, /rudder_angle and /speed_through_water of the state at t_k.

        /odom goes first: it starts the control chain, whose computations use its stamp, not
        the node clocks (which may lag /clock by a step). /ground_truth goes last.
        """
        s = self.settings.value
        if self.obs is None:
            u, v = self.plant.over_ground(self.x)
            m = true = (self.x.x, self.x.y, self.x.psi, u, v, self.x.r)
            cov = None
        else:
            m, true, cov = self.obs.meas, self.obs.truth, self.obs.cov
        if s.publish_fix:
            self._publish_gnss(m)
        else:
            odom = fill_odometry(Odometry(), self.t_ns, *m, s.frame_id, s.child_frame_id)
            if cov is not None:
                fill_odometry_covariance(odom, *cov)
            self.pub_odom.publish(odom)
        period_ns = seconds_to_ns(s.clock_publish_period)
        if self.clock_sent_ns is None or self.t_ns - self.clock_sent_ns >= period_ns:
            self.publish_clock()
        self.pub_rudder.publish(float64_msg(self.x.delta))
        # The log last: it is off the control chain's path (the observer takes the latest).
        self.pub_log.publish(float64_msg(self.x.u_r))
        self.pub_tf.publish(TFMessage(transforms=[fill_transform(
            TransformStamped(), self.t_ns, m[0], m[1], m[2], s.frame_id, self.base_frame)]))
        self.pub_truth.publish(fill_odometry(Odometry(), self.t_ns, *true, s.frame_id,
                                             s.child_frame_id))
        self.sent_at = time.monotonic()
        t = to_seconds(*split_ns(self.t_ns))      # as the nodes and run_batch read it
        if s.time_limit > 0.0 and t >= s.time_limit:
            self._halt('time limit', '%g s' % s.time_limit)

    def _publish_gnss(self, m: tuple) -> None:
        """Publish the measured state as the GNSS: heading, velocity, then the fix."""
        fix, heading, velocity = NavSatFix(), Imu(), TwistWithCovarianceStamped()
        fill_gnss(fix, heading, velocity, self.t_ns,
                  gnss_from_state(NedState(*(float(v) for v in m)), self.datum.value))
        pub_fix, pub_heading, pub_velocity = self.pub_gnss
        pub_heading.publish(heading)
        pub_velocity.publish(velocity)
        pub_fix.publish(fix)

    def publish_clock(self) -> None:
        """Publish /clock at the current state's sim time (once per state at most)."""
        if self.clock_sent_ns != self.t_ns:
            self.pub_clock.publish(fill_clock(ClockMsg(), self.t_ns))
            self.clock_sent_ns = self.t_ns

    def step(self) -> None:
        """Integrate from t_k to t_k+1 with the current command; the governor sets n."""
        dt = self.period_ns * 1e-9
        self.x, self.gov, n = advance(self.plant, self.x, self.gov, self.cmd, dt)
        self.pub_shaft.publish(float64_msg(n))
        self.k += 1
        self._measure()
        t = to_seconds(*split_ns(self.t_ns))
        wall = time.monotonic() - self.wall_start
        self.diag.set(OK if not self.timeouts else WARN, 'running',
                      sim_time_s=t, steps=self.k, lockstep_timeouts=self.timeouts,
                      real_time_factor=t / wall if wall > 0 else 0.0, rudder_cmd_rad=self.cmd,
                      bad_commands=self.bad_commands, seed=self.sensors.value.seed,
                      gnss_samples_lost=self.sea_sampler.gnss_lost)

    def on_recorder_ready(self, msg: Bool) -> None:
        """Note that the bag recorder has matched every per-step topic."""
        self.recorder_ready = self.recorder_ready or msg.data

    def on_complete(self, msg: Bool) -> None:
        """Halt at the final state when the mission is complete (if so configured)."""
        if msg.data and self.settings.value.halt_on_mission_complete:
            self._halt('mission complete')

    def on_failed(self, msg: String) -> None:
        """Halt at the state where the mission failed (if so configured)."""
        if msg.data and self.settings.value.halt_on_mission_complete:
            self._halt('mission failed', msg.data)

    def _halt(self, why: str, detail: str = '') -> None:
        """Stop stepping at the current state (once), with its /clock; say why."""
        if self.halted:
            return
        self.halted = True
        self.publish_clock()
        self.get_logger().info('%s: halted at t = %.1f s%s'
                               % (why, self.t_ns * 1e-9, ' (%s)' % detail if detail else ''))
        self.diag.set(OK, 'halted: %s' % why, sim_time_s=self.t_ns * 1e-9, steps=self.k)
        self.diag.publish()

    def on_cmd(self, msg: Float64) -> None:
        """Take the rudder command; in lockstep it releases the next step."""
        value = msg.data
        if not math.isfinite(value):
            self.bad_commands += 1
            self.get_logger().warn('non-finite /rudder_cmd taken as 0.0',
                                   throttle_duration_sec=5.0)
            value = 0.0
        self.cmd = value
        self.got_command = True
        if (self.settings.value.mode == 'lockstep' and self.running and not self.halted
                and self.active):
            self.step()
            self.publish_state()

    @property
    def running(self) -> bool:
        """True once the start gate has opened."""
        return self.gate.phase == RUNNING

    def _advance_gate(self) -> None:
        """Step the start gate; log what it waits for every few seconds; start when open."""
        s = self.settings.value
        gs = GateSettings(s.mode == 'lockstep', s.lockstep_min_subscribers, s.wait_for_recorder,
                          s.start_delay, s.publish_fix)
        inputs = GateInputs(self.count_subscribers('odom'),
                            self.count_publishers('rudder_cmd'), self.recorder_ready,
                            self.count_subscribers('fix') if s.publish_fix else 0)
        now = time.monotonic()
        self.gate = gate_step(self.gate, now, inputs, gs)
        if self.gate.phase == WAITING:
            missing = waiting_for(inputs, gs)
            self.diag.set(OK, 'waiting for ' + '; '.join(missing), mode=s.mode)
            if now - self.gate_logged_at >= GATE_LOG_PERIOD:
                self.gate_logged_at = now
                self.get_logger().info('not started: waiting for %s' % '; '.join(missing))
        elif self.running:
            self._start()

    def _start(self) -> None:
        self.wall_start = time.monotonic()
        self.get_logger().info('starting in %s mode, control period %.3f s'
                               % (self.settings.value.mode, self.period_ns * 1e-9))
        self.publish_state()

    def lockstep_tick(self) -> None:
        """Start gate, then the lockstep watchdog."""
        now = time.monotonic()
        s = self.settings.value
        if not self.active:
            return      # inactive (lifecycle): the ship's state holds
        if not self.running:
            self._advance_gate()
            return
        if self.halted or now - self.sent_at < s.lockstep_timeout:
            return
        self.timeouts += 1
        if not self.got_command:
            self.get_logger().warn('no /rudder_cmd yet after %.1f s: republishing the initial '
                                   'state' % s.lockstep_timeout)
            self.clock_sent_ns = None     # and its /clock, for whoever joined late
            self.publish_state()
            return
        self.get_logger().warn('no /rudder_cmd within %.1f s at t = %.1f s: waiting for the '
                               'command of this state (a node stalled?)'
                               % (s.lockstep_timeout, self.t_ns * 1e-9),
                               throttle_duration_sec=5.0)
        self.diag.set(WARN, 'waiting for /rudder_cmd', sim_time_s=self.t_ns * 1e-9,
                      steps=self.k, lockstep_timeouts=self.timeouts)
        self.sent_at = now        # the next count a timeout later

    def realtime_tick(self) -> None:
        """Realtime mode: one step per tick with the latest command."""
        if not self.active:
            return
        if not self.running:
            self._advance_gate()
            return
        if not self.halted:
            self.step()
            self.publish_state()


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run ship_sim ship_sim_node``."""
    return run_node(ShipSimNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
