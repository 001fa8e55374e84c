"""
waypoint_manager node: the path and the ship's place on it.

Subscribes
    ``/odom`` (nav_msgs/Odometry): pose in ``map`` (ENU), from ship_sim.
    ``/speed_through_water`` (std_msgs/Float64): surge speed through the water [m/s] from a log
    (ship_sim publishes the plant's u_r); older than ``speed_through_water_timeout`` (sim
    time), the observer assumes ``assumed_speed_through_water``.
    ``/waypoints`` (nav_msgs/Path in ``map``, ENU; reliable, volatile: matches volatile and
    transient-local publishers): new waypoints at run time. Validated like ``waypoints_ned``
    (it is set through that parameter): at most ``max_waypoints`` poses, at least two,
    finite, consecutive points distinct and at least R apart, open path. The pose count and
    the frame are read from the serialized message before it is deserialized
    (:mod:`ship_common.cdr_peek`), so that an oversized message is refused in microseconds
    instead of the 11 s rclpy needs to convert 100,000 poses; bytes that are no nav_msgs/Path
    (truncated, random) are refused the same way. Accepted, the path is replaced,
    /path republished and the mission restarts at leg 1; refused, the old path stays and
    /diagnostics says why (``waypoints_refused``). Either way the verdict is published on
    ``/waypoints_verdict``.
Publishes
    ``/path`` (nav_msgs/Path, transient local): the planned path in ``map``, sampled every
    ``path_sample_step`` m, for late joiners and displays; at most ``path_max_points`` points
    (a finer step is coarsened to fit, and the node says so in its log and on /diagnostics).
    ``/path_reference`` (geometry_msgs/PoseStamped): for each odometry message, the origin
    (x_p(theta*), y_p(theta*)) of the path-tangential frame and its orientation gamma_p, in
    ``map`` (ENU yaw); stamp = the stamp of the odometry it answers.
    ``/mission_complete`` (std_msgs/Bool, transient local): true once the last waypoint is
    reached; published on change.
    ``/mission_failed`` (std_msgs/String, transient local): '' while the mission stands, else
    why it failed, e.g. 'passed waypoint 4 at 212 m off the path' (see waypoint_manager.path).
    ``/current_estimate`` (geometry_msgs/Vector3Stamped): the current observer's estimate of
    the ocean current in ``map`` (ENU) [m/s], stamp = the odometry it used.
    ``/waypoints_verdict`` (diagnostic_msgs/DiagnosticStatus, transient local): the verdict on
    the last /waypoints message: level OK (accepted) or ERROR (refused), message ``accepted:
    ...`` or ``refused: <reason>``, values ``stamp_ns`` (the header stamp of the message it
    answers) and ``waypoints``. send_waypoints waits for it.
    ``/diagnostics``: active leg, progress, theta*, switching rule, dropped messages, the
    feasibility of the remaining legs (ERROR when one is infeasible, WARN when slow), heading
    loops (WARN), the failure reason (ERROR). Keys: waypoint_manager.diag_keys.

Action server
    ``/follow_path`` (vf_interfaces/action/FollowPath): a route as a goal (poses in ``map``,
    ENU, validated as /waypoints is, and an optional path type); feedback every
    ``feedback_period`` of sim time (leg, cross-track error, distance remaining, time to go,
    the current estimate, the pose); the result names the outcome kind
    (:mod:`ship_common.outcomes`) and why. A new goal, a route on /waypoints or a
    ``waypoints_ned`` set ends the running goal as ``preempted`` (the new route is followed
    at once); a cancel ends it as ``cancelled``, and then, as after any end of a route in
    ``await_goal`` mode, the ship holds its course (:mod:`waypoint_manager.route_goal`).
    Locked (run_mission --locked) goals are refused, except with ``await_goal``, where goals
    are the way routes come in. In ``await_goal`` mode the node starts without a route,
    holding the heading of the first odometry, and a route's completion or failure does not
    end the mission: the next goal is awaited.

Topic names are relative: ``-r __ns:=/NS`` moves them to ``/NS/...``. /odom and
/speed_through_water are subscribed reliable or best effort as ``odom_reliability`` and
``speed_through_water_reliability`` say (``auto``: ship_ros.qos_watch). It is a managed node
(ship_ros.lifecycle): inactive, it publishes no path reference (the guidance then publishes no
heading reference and the autopilot holds the rudder amidships once its input goes stale).

Odometry no core can use (NaN or inf, a zero quaternion, a position beyond 1e7 m; see
:mod:`ship_ros.ros_conversions`), or stamped more than an hour from both the last accepted
stamp and the node clock (:mod:`ship_common.stamp_guard`, ``MAX_CLOCK_LEAD``), is dropped (no
reference is published for it) and counted on /diagnostics with the reason.
"""

import math
from typing import Any

from diagnostic_msgs.msg import DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped, Vector3Stamped
from nav_msgs.msg import Odometry, Path as PathMsg
from rclpy.action import ActionServer, CancelResponse, GoalResponse
from rclpy.action.server import GoalEvent
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from std_msgs.msg import Bool, Float64, String

from ship_common.cdr_peek import header_and_sequence_length, NotCdr
from ship_common.inputs import DataClock, is_stale
from ship_common.stamp_guard import MAX_CLOCK_LEAD, StampGuard
from ship_common import outcomes
from ship_ros.lifecycle import ManagedNode
from ship_ros.node_support import (Diagnostics, ERROR, fast_publisher, LATCHED, OK,
                                   ParamBinding, run_node, WARN)
from ship_ros.qos_watch import QosWatch
from ship_ros.ros_conversions import (fill_path, fill_path_reference, fill_vector_ned,
                                      MessageRefused, odometry_to_measurement,
                                      path_to_points_ned)
from waypoint_manager import diag_keys as K
from waypoint_manager.current_observer import ObserverParams
from waypoint_manager.mission_check import (CheckParams, CheckState, INFEASIBLE,
                                            leg_directions, LoopState, mission_check, SLOW)
from waypoint_manager.path import (check_waypoint_count, make_path, PathParams, PathState,
                                   sample_step_within)
from waypoint_manager.route_goal import (feedback, GOAL_PATH_TYPES, GoalRun, hold_reference,
                                         HoldLine, outcome)
from waypoint_manager.settings import WaypointNodeSettings
from vf_interfaces.action import FollowPath

#: /waypoints: reliable and volatile, so both volatile and transient-local publishers match.
WAYPOINTS_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                           durability=DurabilityPolicy.VOLATILE)


class WaypointManagerNode(ManagedNode):
    """Thin node around :mod:`waypoint_manager.path` (a managed node)."""

    def __init__(self, **kwargs: Any) -> None:
        """Create the node; ``kwargs`` go to rclpy's Node (context, parameter_overrides)."""
        super().__init__('waypoint_manager', **kwargs)

    def setup(self) -> None:
        """Declare and validate the parameters; create the endpoints (lifecycle configure)."""
        self.settings = ParamBinding(self, WaypointNodeSettings,
                                     on_change=lambda _s: self._publish_path())
        self.params = ParamBinding(
            self, PathParams, on_change=self._new_path,
            check=lambda p: check_waypoint_count(len(p.waypoints_ned),
                                                 self.settings.value.max_waypoints))
        self.observer = ParamBinding(self, ObserverParams)
        self.checks = ParamBinding(self, CheckParams)
        self.path = make_path(self.params.value)
        self.gammas = leg_directions(self.params.value.waypoints())
        self.state = PathState()
        self.cstate = CheckState()
        self.verdict = ''
        self.loops = 0
        self.u_water: tuple[float, float] | None = None   # (value [m/s], sim time [s])
        self.clock = DataClock()
        # Odometry stamps far from the last accepted one and from the node clock are dropped
        # (ship_common.stamp_guard); the band is the clock's lead, as no step is integrated here.
        self.stamps = StampGuard(MAX_CLOCK_LEAD)
        self.refused = '-'
        self.dropped = 0
        self.last_leg = -1
        self.pub_ref = fast_publisher(self, PoseStamped, 'path_reference')
        self.pub_path = self.create_publisher(PathMsg, 'path', LATCHED)
        self.pub_done = self.create_publisher(Bool, 'mission_complete', LATCHED)
        self.pub_failed = self.create_publisher(String, 'mission_failed', LATCHED)
        self.pub_current = fast_publisher(self, Vector3Stamped, 'current_estimate')
        self.pub_verdict = self.create_publisher(DiagnosticStatus, 'waypoints_verdict', LATCHED)
        self.diag = Diagnostics(self, K.STATUS_NAME)
        self.qos = QosWatch(self, self.diag)
        s = self.settings.value
        self.qos.sensor_subscription(Odometry, 'odom', self.on_odom, s.odom_reliability)
        self.qos.sensor_subscription(Float64, 'speed_through_water', self.on_speed,
                                     s.speed_through_water_reliability)
        self.create_subscription(PathMsg, 'waypoints', self.on_waypoints_raw, WAYPOINTS_QOS,
                                 raw=True)
        self._publish_path()
        self.pub_done.publish(Bool(data=False))
        self.pub_failed.publish(String(data=''))
        self.infeasible_sent = False
        self.diag.set(OK, 'waiting for /odom', legs=self._n_legs(),
                      path_length_m=self.path.length, path_type=self.params.value.path_type)
        # /follow_path: the running goal, its route, the course held between routes.
        self.goal: Any = None
        self.goal_run: GoalRun | None = None
        self.taking_goal = False
        self.goal_ends: dict[int, tuple] = {}   # id(goal handle) -> (kind, result) to send
        self.feedback_due = 0.0
        self.last_pose: tuple[float, float, float, int] | None = None  # x, y, gamma_p, leg
        self.hold: HoldLine | None = None
        self.hold_first = s.await_goal       # hold the heading of the first odometry
        self.action = ActionServer(self, FollowPath, 'follow_path',
                                   execute_callback=self._goal_result,
                                   goal_callback=self._goal_request,
                                   handle_accepted_callback=self._goal_accepted,
                                   cancel_callback=self._cancel_request)

    def refuse_if_locked(self, what: str) -> str:
        """Let the route of an accepted goal through (await_goal); else as a managed node."""
        return '' if getattr(self, 'taking_goal', False) else super().refuse_if_locked(what)

    def on_inactive(self) -> None:
        """Deactivated: a running goal ends as aborted."""
        if self.goal is not None:
            self._end_goal(outcomes.ABORTED, 'the waypoint manager was deactivated')

    def _goal_request(self, goal: Any) -> GoalResponse:
        """Accept a goal while active (locked: only with await_goal); its route is checked next."""
        if not self.active:
            self.get_logger().warn('refused a /follow_path goal: the node is not active')
            return GoalResponse.REJECT
        if not self.settings.value.await_goal and self.refuse_if_locked('a /follow_path goal'):
            return GoalResponse.REJECT
        return GoalResponse.ACCEPT

    def _cancel_request(self, goal_handle: Any) -> CancelResponse:
        """Cancel the running goal (ended right after rclpy marks it canceling)."""
        if goal_handle is not self.goal:
            return CancelResponse.REJECT
        if not self.settings.value.await_goal and self.refuse_if_locked('a /follow_path cancel'):
            return CancelResponse.REJECT
        self.executor.create_task(self._cancelled, goal_handle)
        return CancelResponse.ACCEPT

    def _cancelled(self, goal_handle: Any) -> None:
        if goal_handle is self.goal:
            self._end_goal(outcomes.CANCELLED, 'cancelled by the client')

    def _goal_accepted(self, goal_handle: Any) -> None:
        """Follow the goal's route at once (the running goal is preempted), or refuse it."""
        # Executing from now on; the result is produced when the route ends (_end_goal), so
        # that no coroutine waits in the executor the whole route long (LeanExecutor).
        goal_handle._update_state(GoalEvent.EXECUTE)
        req = goal_handle.request
        frames = {p.header.frame_id for p in req.poses}
        reason = self._refusal(frames.pop() if len(frames) == 1 else '%d frames' % len(frames),
                               len(req.poses))
        if not reason and req.path_type not in GOAL_PATH_TYPES:
            reason = 'path_type %r is none of %s' % (req.path_type, ', '.join(
                repr(t) for t in GOAL_PATH_TYPES))
        if not reason:
            msg = PathMsg(poses=list(req.poses))
            pts = path_to_points_ned(msg)
            params = [Parameter('waypoints_ned', value=[c for p in pts for c in p])]
            if req.path_type:
                params.append(Parameter('path_type', value=req.path_type))
            self.taking_goal = True
            try:
                res = self.set_parameters_atomically(params)
            finally:
                self.taking_goal = False
            reason = '' if res.successful else ' '.join(res.reason.split())
        if reason:
            self.get_logger().warn('refused a /follow_path route: %s' % reason)
            self._finish(goal_handle, outcomes.REFUSED, 'refused: %s' % reason, 0.0, 0)
            return
        if self.goal is not None:
            self._end_goal(outcomes.PREEMPTED, 'replaced by a newer /follow_path goal')
        self.goal = goal_handle
        self.goal_run = GoalRun(self._now(), self._n_legs(), self.settings.value.goal_time_limit)
        self.feedback_due = -1.0
        self.get_logger().info('following a /follow_path route: %d legs' % self._n_legs())

    def _goal_result(self, goal_handle: Any) -> Any:
        """Execute callback: set the terminal state chosen by _finish; return its result."""
        kind, result = self.goal_ends.pop(id(goal_handle))
        if kind == outcomes.COMPLETED:
            goal_handle.succeed()
        elif kind == outcomes.CANCELLED:
            goal_handle.canceled()
        else:
            goal_handle.abort()
        return result

    def _finish(self, goal_handle: Any, kind: str, reason: str, elapsed: float,
                legs: int) -> None:
        """Produce the result of ``goal_handle`` (through the execute callback)."""
        result = FollowPath.Result(outcome=kind, reason=reason, elapsed=float(elapsed),
                                   legs_completed=int(legs))
        self.goal_ends[id(goal_handle)] = (kind, result)
        self.action.notify_execute(goal_handle, None)

    def _end_goal(self, kind: str, reason: str) -> None:
        """End the running goal with ``kind``; hold the course unless a new route follows."""
        gh, run = self.goal, self.goal_run
        self.goal = self.goal_run = None
        t = self._now()
        done = run.legs if kind == outcomes.COMPLETED else (
            self.last_pose[3] if self.last_pose else 0)
        self.get_logger().info('/follow_path goal ended: %s (%s)' % (kind, reason))
        self._finish(gh, kind, reason, t - run.start_t, done)
        if kind != outcomes.PREEMPTED:
            self._hold('after a route that ended %s' % kind)

    def _hold(self, why: str) -> None:
        """Hold the course: a straight line from the last pose along its leg's direction."""
        if self.last_pose is None:
            self.hold_first = True
            return
        x, y, gamma, _leg = self.last_pose
        self.hold = HoldLine(x, y, gamma, why)
        self.get_logger().info('holding the course %.1f deg from (%.1f, %.1f) m NED %s'
                               % (math.degrees(gamma) % 360.0, x, y, why))

    def _n_legs(self) -> int:
        return len(self.params.value.waypoints_ned) // 2 - 1

    def _new_path(self, params: PathParams) -> None:
        if self.goal is not None and not self.taking_goal:
            self._end_goal(outcomes.PREEMPTED, 'replaced by a route on /waypoints or a '
                           'waypoints_ned set')
        self.hold = None
        self.hold_first = False
        self.path = make_path(params)
        self.gammas = leg_directions(params.waypoints())
        self.state = PathState()
        # The current estimate stays (the water did not change); the loop count restarts.
        self.cstate = CheckState(self.cstate.observer, LoopState())
        self.last_leg = -1
        self.pub_failed.publish(String(data=''))
        self.infeasible_sent = False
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
        self.pub_path.publish(fill_path(PathMsg(), self.path.sample(step), s.frame_id,
                                        self.get_clock().now().nanoseconds))

    def on_speed(self, msg: Float64) -> None:
        """Keep the latest speed through the water (a log) with its receive time (sim)."""
        if math.isfinite(msg.data):
            self.u_water = (float(msg.data), self._now())

    def on_waypoints_raw(self, data: bytes) -> None:
        """Refuse an oversized, foreign or malformed /waypoints (a verdict); else apply it."""
        try:
            head = header_and_sequence_length(data)
        except NotCdr as exc:
            self._refuse('not a nav_msgs/Path (%s)' % exc, None, 0)
            return
        refusal = self._refusal(head.frame_id, head.count)
        if refusal:
            self._refuse(refusal, head.stamp_ns, head.count)
            return
        try:
            msg = deserialize_message(data, PathMsg)
        except Exception as exc:  # noqa: B902 - rclpy raises RMWError, a RuntimeError, or more
            self._refuse('not a nav_msgs/Path (%d bytes that do not deserialize: %s)'
                         % (len(data), ' '.join(str(exc).split())), head.stamp_ns, head.count)
            return
        self.on_waypoints(msg)

    def _refusal(self, frame_id: str, count: int) -> str:
        frame = self.settings.value.frame_id
        if frame_id != frame:
            return 'frame_id is %r, expected %r' % (frame_id, frame)
        if count < 2:
            return 'needs at least two poses, got %d' % count
        limit = self.settings.value.max_waypoints
        if count > limit:
            return '%d poses, more than max_waypoints = %d' % (count, limit)
        return ''

    def on_waypoints(self, msg: PathMsg) -> None:
        """Validate new waypoints (through the ``waypoints_ned`` parameter) and apply them."""
        stamp_ns = msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec
        refusal = self._refusal(msg.header.frame_id, len(msg.poses))
        if refusal:
            self._refuse(refusal, stamp_ns, len(msg.poses))
            return
        pts = path_to_points_ned(msg)
        flat = [c for p in pts for c in p]
        res = self.set_parameters([Parameter('waypoints_ned', value=flat)])[0]
        if not res.successful:
            self._refuse(res.reason, stamp_ns, len(pts))
            return
        self.refused = '-'
        self._verdict(OK, 'accepted: %d waypoints, %d legs; restarting at leg 1'
                      % (len(pts), len(pts) - 1), stamp_ns, len(pts))
        self.get_logger().info('new waypoints from /waypoints: %d legs' % (len(pts) - 1))
        self.diag.set(OK, 'new waypoints from /waypoints: %d legs, restarting at leg 1'
                      % (len(pts) - 1), **{K.WAYPOINTS_REFUSED: '-', K.LEGS: len(pts) - 1,
                                           K.LEG: 1, K.FAILURE: '-',
                                           K.MISSION_COMPLETE: 'false'})
        self.diag.publish()

    def _verdict(self, level: bytes, message: str, stamp_ns: int | None, count: int) -> None:
        st = DiagnosticStatus(level=level, name=K.VERDICT_NAME, message=message,
                              hardware_id=self.get_fully_qualified_name())
        st.values = [KeyValue(key=K.VERDICT_STAMP, value='-' if stamp_ns is None
                              else str(stamp_ns)),
                     KeyValue(key=K.VERDICT_WAYPOINTS, value=str(count))]
        self.pub_verdict.publish(st)

    def _refuse(self, reason: str, stamp_ns: int | None, count: int) -> None:
        self.refused = ' '.join(reason.split())
        self._verdict(ERROR, 'refused: %s' % self.refused, stamp_ns, count)
        self.get_logger().warn('refused /waypoints (old path kept): %s' % self.refused)
        self.diag.set(WARN, 'refused /waypoints, old path kept: %s' % self.refused,
                      **{K.WAYPOINTS_REFUSED: self.refused})
        self.diag.publish()

    def _speed_through_water(self) -> float | None:
        if self.u_water is None:
            return None
        value, rx = self.u_water
        stale = is_stale(rx, self._now(), self.settings.value.speed_through_water_timeout)
        return None if stale else value

    def _now(self) -> float:
        """Sim time [s]: the node clock, or the newest odometry stamp if later (DataClock)."""
        return self.clock.now(self.get_clock().now().nanoseconds * 1e-9)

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
        step = self.stamps.check(m.t, self.get_clock().now().nanoseconds * 1e-9)
        if not step.ok:
            self.dropped += 1
            self.diag.set(WARN, 'dropped odometry: %s' % step.reason,
                          dropped_messages=self.dropped)
            self.get_logger().warn('dropped odometry: %s (%d so far)'
                                   % (step.reason, self.dropped), throttle_duration_sec=5.0)
            return
        self.clock.saw(m.t)
        if not self.active:
            return      # inactive (lifecycle): no path reference, no verdicts
        frame = self.settings.value.frame_id
        if self.hold_first:
            self.hold_first = False
            self.hold = HoldLine(m.x, m.y, m.psi, 'before the first route')
        if self.hold is not None:
            # No route (await_goal): the course held, answered as any leg.
            x_p, y_p, gamma_p = hold_reference(self.hold, m.x, m.y)
            self.pub_ref.publish(fill_path_reference(PoseStamped(), m.stamp_ns, x_p, y_p,
                                                     gamma_p, frame))
            if not self.diag.message.startswith('holding'):
                self.diag.set(OK, 'holding the course %.1f deg %s, awaiting a route'
                              % (math.degrees(self.hold.gamma) % 360.0, self.hold.why))
                self.diag.publish()
            return
        was_complete, was_failed = self.state.complete, self.state.failure
        ref, self.state = self.path.query(m.x, m.y, self.state)
        self.last_pose = (m.x, m.y, float(ref.gamma_p), int(ref.leg))
        self.pub_ref.publish(fill_path_reference(PoseStamped(), m.stamp_ns, ref.x_p, ref.y_p,
                                                 ref.gamma_p, frame))
        check, self.cstate = mission_check(self.cstate, m.t, ref.leg, m.u, m.v, m.psi,
                                           self._speed_through_water(), self.gammas,
                                           self.observer.value, self.checks.value)
        cur = check.current
        self.pub_current.publish(fill_vector_ned(Vector3Stamped(), m.stamp_ns, cur.v_n,
                                                 cur.v_e, frame))
        level, text = self._status(ref, check)
        self.diag.set(level, text,
                      progress=ref.progress, theta_m=ref.theta, last_switch=ref.switched or '-',
                      dropped_messages=self.dropped, current_speed_m_s=cur.speed(),
                      current_toward_deg=math.degrees(cur.direction()) % 360.0,
                      **{K.LEG: ref.leg + 1, K.LEGS: self._n_legs(),
                         K.MISSION_COMPLETE: str(ref.complete).lower(),
                         K.FAILURE: ref.failure or '-', K.FEASIBILITY: check.verdict,
                         K.FEASIBILITY_DETAIL: check.message, K.HEADING_LOOPS: check.loops,
                         K.LEG_HEADING_LOOPS: check.leg_loops,
                         K.WAYPOINTS_REFUSED: self.refused})
        changed = check.verdict != self.verdict or check.loops != self.loops
        self.verdict, self.loops = check.verdict, check.loops
        if ref.failure and not was_failed:
            self.get_logger().error('mission failed at t = %.1f s: %s' % (m.t, ref.failure))
            self.pub_failed.publish(String(data=ref.failure))
            changed = True
        if changed and check.verdict == INFEASIBLE:
            self.get_logger().error('infeasible %s' % check.message)
            if not (ref.failure or self.infeasible_sent):
                # The in-process runner ends the mission here; the suite learns it the same way
                # as any failure (run_mission stops, the sim halts), not only from /diagnostics.
                self.infeasible_sent = True
                self.pub_failed.publish(String(data='infeasible %s' % check.message))
        if changed or ref.leg != self.last_leg or ref.complete != was_complete:
            if ref.switched:
                self.get_logger().info('leg %d of %d (switched by %s) at t = %.1f s'
                                       % (ref.leg + 1, self._n_legs(), ref.switched, m.t))
            self.last_leg = ref.leg
            self.diag.publish()
        if ref.complete and not was_complete:
            self.get_logger().info('mission complete at t = %.1f s' % m.t)
            self.pub_done.publish(Bool(data=True))
        failure = ref.failure or ('infeasible %s' % check.message
                                  if check.verdict == INFEASIBLE else '')
        if self.goal is not None:
            self._goal_step(m, ref, cur, failure)
        elif self.settings.value.await_goal and (ref.complete or failure):
            self._hold('after a route on /waypoints that ended %s'
                       % ('completed' if ref.complete else 'failed'))

    def _goal_step(self, m: Any, ref: Any, cur: Any, failure: str) -> None:
        """Feedback of the running goal every feedback_period; its end, once it has ended."""
        run = self.goal_run
        if m.t >= self.feedback_due:
            self.feedback_due = m.t + self.settings.value.feedback_period
            f = feedback(run, m.x, m.y, m.u, m.v, ref, self.path.length, cur.v_n, cur.v_e)
            msg = FollowPath.Feedback(leg=f.leg, legs=f.legs,
                                      cross_track_error=f.cross_track_error,
                                      distance_remaining=f.distance_remaining,
                                      time_to_go=f.time_to_go, current_north=f.current_north,
                                      current_east=f.current_east)
            fill_path_reference(msg.current_pose, m.stamp_ns, m.x, m.y, m.psi,
                                self.settings.value.frame_id)
            self.goal.publish_feedback(msg)
        end = outcome(run, m.t, ref.complete, failure)
        if end is not None:
            self._end_goal(*end)

    def _status(self, ref: Any, check: Any) -> tuple[bytes, str]:
        """Level and message of /diagnostics: failure, then infeasible, slow, loops."""
        if ref.failure:
            return ERROR, 'mission failed: %s' % ref.failure
        if ref.complete:
            return OK, 'mission complete'
        leg = 'following leg %d of %d' % (ref.leg + 1, self._n_legs())
        if check.verdict == INFEASIBLE:
            return ERROR, 'infeasible %s' % check.message
        if check.verdict == SLOW:
            return WARN, '%s; slow %s' % (leg, check.message)
        if check.leg_loops:
            return WARN, '%s; %d heading loop(s) on this leg' % (leg, check.leg_loops)
        return OK, leg


def main(args: list[str] | None = None) -> int:
    """Entry point of ``ros2 run waypoint_manager waypoint_manager_node``."""
    return run_node(WaypointManagerNode, args)


if __name__ == '__main__':
    raise SystemExit(main())
