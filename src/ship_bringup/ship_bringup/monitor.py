"""
The supervisor's own node: watches the graph, progress and completion of a mission.

Besides progress it counts the publishers of the topics one mission has exactly one of
(:data:`SINGLE_PUBLISHER`): a second /clock or /odom publisher (or a second guidance or
autopilot) means another mission or a stray node shares the ROS_DOMAIN_ID, and the two would
mix silently. In a namespace (run_mission --namespace) it watches that namespace's topics and
nodes only, so two missions share a domain. It also drives the nodes' lifecycle transitions
(:meth:`Monitor.transition`) for a managed start.

Changes from outside. Once the mission is under way (the first state after the start, sim
time > 0: the supervisor changes nothing after that), every change made to the suite by
another process is a change from outside, and it is kept in :attr:`Monitor.changes` (as
:class:`Change`) and published on ``outside_changes`` (std_msgs/String, JSON, transient
local: the bag records it): a parameter set (``/parameter_events``, which rclpy publishes for
every node), a lifecycle transition (each node's ``transition_event``), a pause or a resume of
the guidance (``guidance_paused``), and a route on /waypoints (the waypoint manager's
``waypoints_verdict``, accepted or refused). With ``routes_expected`` (run_mission
--await-goal) routes are the suite's input, not changes: neither a route on /waypoints nor
the waypoint manager's route parameters (``waypoints_ned``, ``path_type``, which a
/follow_path goal sets) is listed. A locked suite (run_mission --locked) refuses
them; what a node refuses changes nothing and is not listed.

The per-step topics it watches (/odom for the sim time, /cross_track_error for the progress
line) are taken serialized and only the fields it shows are read out of the bytes
(:mod:`ship_common.cdr_peek`), and it spins in the nodes' executor
(:class:`ship_ros.executor.LeanExecutor`): the supervisor costs a mission a small share of
what a node costs, not the most CPU of its processes (measured: 1.6 ms per state with
rclpy's executor and whole messages, docs/benchmarks.md).
"""

import json
import math
import time
from typing import Any, Callable, NamedTuple

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from lifecycle_msgs.msg import State, Transition, TransitionEvent
from lifecycle_msgs.srv import ChangeState, GetState
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import ParameterEvent, ParameterType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, qos_profile_sensor_data, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import Bool, Float64, String

from ship_common.cdr_peek import float64_value, header_stamp, NotCdr
from ship_common.registry import NODES
from ship_ros.executor import LeanExecutor
from ship_ros.node_support import LATCHED
from ship_ros.service_call import call_service
from ship_common.timeutil import to_seconds
from waypoint_manager import diag_keys as K

#: The sim's /diagnostics status (ship_sim.node): its message starts with 'halted' at a halt.
SIM_STATUS = 'ship_sim: plant'
#: Topics that exactly one node of a mission publishes: the state and the control chain.
SINGLE_PUBLISHER = ('/clock', '/odom', '/path_reference', '/heading_ref', '/rudder_cmd')
#: The waypoint manager's parameters that carry a route (a /waypoints route, a goal).
ROUTE_PARAMETERS = ('waypoints_ned', 'path_type')
#: The primary state each lifecycle transition ends in (its id in lifecycle_msgs/State).
GOAL_STATE = {'configure': State.PRIMARY_STATE_INACTIVE, 'activate': State.PRIMARY_STATE_ACTIVE,
              'deactivate': State.PRIMARY_STATE_INACTIVE,
              'shutdown': State.PRIMARY_STATE_FINALIZED}


#: The primary lifecycle states (the others are transition states).
PRIMARY_STATES = (State.PRIMARY_STATE_UNCONFIGURED, State.PRIMARY_STATE_INACTIVE,
                  State.PRIMARY_STATE_ACTIVE, State.PRIMARY_STATE_FINALIZED)
#: QoS of ``outside_changes``: every change kept for a late subscriber (the recorder).
CHANGES_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)


class Change(NamedTuple):
    """One change made to the suite from outside during a mission."""

    t: float        #: sim time the supervisor had reached [s]
    node: str       #: the node changed (fully qualified)
    kind: str       #: parameter, lifecycle, pause or route
    detail: str     #: what changed, for people

    def line(self) -> str:
        """One line for run_mission's output."""
        return ('changed from outside at t = %.1f s: %s %s: %s'
                % (self.t, self.node, self.kind, self.detail))


def parameter_text(p: Any) -> str:
    """``name = value`` of an rcl_interfaces/Parameter (arrays by their length)."""
    v = p.value
    simple = {ParameterType.PARAMETER_BOOL: 'bool_value',
              ParameterType.PARAMETER_INTEGER: 'integer_value',
              ParameterType.PARAMETER_DOUBLE: 'double_value',
              ParameterType.PARAMETER_STRING: 'string_value'}
    if v.type in simple:
        return '%s = %r' % (p.name, getattr(v, simple[v.type]))
    arrays = ('byte_array_value', 'bool_array_value', 'integer_array_value',
              'double_array_value', 'string_array_value')
    n = max(len(getattr(v, a)) for a in arrays)
    return '%s = [%d values]' % (p.name, n)


def progress_text(sim_time: float, leg: str, y_e: float) -> str:
    """Return the progress line: sim time, leg, cross-track error ('-' until one is known)."""
    ye = '%+7.2f' % y_e if math.isfinite(y_e) else '%7s' % '-'
    return 't = %7.1f s   leg %-5s   y_e = %s m' % (sim_time, leg, ye)


class Monitor:
    """A small rclpy node in the supervisor process (its own context)."""

    def __init__(self, namespace: str = '',
                 nodes: tuple[str, ...] = tuple(n.name for n in NODES),
                 routes_expected: bool = False) -> None:
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context,
                   signal_handler_options=SignalHandlerOptions.NO)
        self.namespace = '/' + namespace.strip('/') if namespace.strip('/') else '/'
        self.node = Node('mission_monitor', namespace=self.namespace, context=self.context)
        self.executor = LeanExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.sim_time = 0.0
        self.y_e = float('nan')
        self.leg = '-'
        self.complete = False
        self.failure = ''   # why the mission failed: /mission_failed, or an infeasible leg
        # Best effort: it matches a reliable and a best-effort odometry source alike.
        self.node.create_subscription(Odometry, 'odom', self._odom, qos_profile_sensor_data,
                                      raw=True)
        self.node.create_subscription(Float64, 'cross_track_error', self._cte, 10, raw=True)
        self.node.create_subscription(Bool, 'mission_complete', self._done, LATCHED)
        # Deep: a loaded machine can starve this process for seconds, and the waypoint
        # manager's verdict (an infeasible leg) is one message among every node's statuses.
        self.node.create_subscription(DiagnosticArray, 'diagnostics', self._diag, 1000)
        self.node.create_subscription(String, 'mission_failed', self._failed, LATCHED)
        # The bag recorder's progress: the latest state whose answers are all in (-1: none).
        self.recorder_complete = -1.0
        self.node.create_subscription(Float64, 'recorder_complete', self._recorded, LATCHED)
        self.sim_halted = False
        self.halt_time: float | None = None    # the sim's time at its halt [s], from its status
        self.halt_steps: int | None = None     # the index of the state it halted at
        # Changes from outside (module docstring), from the first state past the start on.
        self.changes: list[Change] = []
        self.armed = False
        self.routes_expected = routes_expected
        prefix = self.namespace.rstrip('/') + '/'
        self._suite = {prefix + n: n for n in nodes}
        self.pub_changes = self.node.create_publisher(String, 'outside_changes', CHANGES_QOS)
        self.node.create_subscription(ParameterEvent, '/parameter_events', self._param_event,
                                      1000)
        for n in nodes:
            self.node.create_subscription(
                TransitionEvent, '%s/transition_event' % n,
                lambda msg, n=n: self._transition(prefix + n, msg), 100)
        self.paused: bool | None = None
        self.node.create_subscription(Bool, 'guidance_paused', self._paused, LATCHED)
        self.node.create_subscription(DiagnosticStatus, 'waypoints_verdict', self._route,
                                      LATCHED)

    def _odom(self, data: bytes) -> None:
        try:
            self.sim_time = to_seconds(*header_stamp(data))
        except NotCdr:
            pass        # not a state this node can read: the time stays where it was
        self.armed = self.armed or self.sim_time > 0.0

    def _change(self, node: str, kind: str, detail: str) -> None:
        if not self.armed:
            return
        c = Change(self.sim_time, node, kind, detail)
        self.changes.append(c)
        self.pub_changes.publish(String(data=json.dumps(c._asdict())))

    def _param_event(self, msg: ParameterEvent) -> None:
        # Only values changed: declarations (new_parameters) come with a node's start.
        changed = msg.changed_parameters
        if self.routes_expected and self._suite.get(msg.node) == 'waypoint_manager':
            changed = [p for p in changed if p.name not in ROUTE_PARAMETERS]
        if msg.node in self._suite and changed:
            self._change(msg.node, 'parameter', ', '.join(parameter_text(p) for p in changed))

    def _transition(self, node: str, msg: TransitionEvent) -> None:
        # One per transition: the event that ends in a primary state (lifecycle_msgs/State).
        if msg.goal_state.id in PRIMARY_STATES:
            self._change(node, 'lifecycle', '%s -> %s' % (msg.start_state.label,
                                                          msg.goal_state.label))

    def _paused(self, msg: Bool) -> None:
        was, self.paused = self.paused, bool(msg.data)
        if was is not None and was != self.paused:
            self._change(self.namespace.rstrip('/') + '/vf_guidance', 'pause',
                         'guidance paused' if self.paused else 'guidance resumed')

    def _route(self, msg: DiagnosticStatus) -> None:
        if self.routes_expected:
            return
        self._change(msg.hardware_id or 'waypoint_manager', 'route',
                     'a route on /waypoints: %s' % msg.message)

    def _cte(self, data: bytes) -> None:
        try:
            self.y_e = float64_value(data)
        except NotCdr:
            pass

    def _recorded(self, msg: Float64) -> None:
        self.recorder_complete = max(self.recorder_complete, float(msg.data))

    def _done(self, msg: Bool) -> None:
        self.complete = self.complete or msg.data

    def _failed(self, msg: String) -> None:
        if msg.data and not self.failure:
            self.failure = msg.data

    def _diag(self, msg: DiagnosticArray) -> None:
        for st in msg.status:
            if st.name == SIM_STATUS and st.message.startswith('halted'):
                self.sim_halted = True
                vals = {kv.key: kv.value for kv in st.values}
                try:
                    self.halt_time = float(vals['sim_time_s'])
                    self.halt_steps = int(vals['steps'])
                except (KeyError, ValueError):
                    pass
            if st.name == K.STATUS_NAME:
                vals = {kv.key: kv.value for kv in st.values}
                if K.LEG in vals:
                    self.leg = '%s/%s' % (vals[K.LEG], vals.get(K.LEGS, '?'))
                if vals.get(K.FEASIBILITY) == 'infeasible' and not self.failure:
                    self.failure = 'infeasible %s' % vals.get(K.FEASIBILITY_DETAIL, '?')

    def spin(self, timeout: float) -> None:
        """Process callbacks for up to ``timeout`` seconds."""
        self.executor.spin_once(timeout_sec=timeout)

    def missing(self, names: tuple[str, ...]) -> list[str]:
        """Nodes of ``names`` not (yet) in the graph."""
        present = {name for name, ns in self.node.get_node_names_and_namespaces()
                   if ns == self.namespace}
        return [n for n in names if n not in present]

    def graph_ready(self, names: tuple[str, ...]) -> bool:
        """Return True when every node of ``names`` is in the graph."""
        return not self.missing(names)

    def publisher_counts(self, topics: tuple[str, ...] = SINGLE_PUBLISHER) -> dict[str, int]:
        """Return {topic: number of publishers in the graph}."""
        return {t: self.node.count_publishers(t.lstrip('/')) for t in topics}

    def end_time(self, deadline_s: float = 10.0) -> float:
        """
        Return the sim time the mission ended at [s]: the sim's own, once it says it halted.

        The odometry this node saw last may lag the sim on a loaded machine (best effort);
        the sim's halt status carries the time of its last state. Without a halt status
        within ``deadline_s`` (a sim told not to halt), the last odometry's time.
        """
        end = time.monotonic() + deadline_s
        while self.halt_time is None and time.monotonic() < end:
            self.spin(0.05)
        return self.sim_time if self.halt_time is None else max(self.halt_time, self.sim_time)

    def progress_line(self) -> str:
        """One line: sim time, leg, cross-track error (:func:`progress_text`)."""
        return progress_text(self.sim_time, self.leg, self.y_e)

    def _call(self, srv_type: type, service: str, request: object, timeout: float,
              settled: Callable[[], Any] | None = None) -> Any:
        """Call a service of this namespace (resent until answered); None past ``timeout``."""
        return call_service(self.node, self.spin, srv_type, service, request, timeout,
                            settled=settled)

    def state_of(self, node: str, timeout: float = 30.0) -> Any:
        """Return ``node``'s lifecycle state (lifecycle_msgs/State), None without an answer."""
        res = self._call(GetState, '%s/get_state' % node, GetState.Request(), timeout)
        return None if res is None else res.current_state

    def transition(self, node: str, label: str, timeout: float = 30.0) -> str | None:
        """
        Drive ``node`` through the lifecycle transition ``label`` (configure, activate ...).

        Return None on success, else why not (no service, refused, the state it is in). A
        request whose answer was lost took effect when the node is in the goal state: it is
        not sent again then (:mod:`ship_ros.service_call`).
        """
        ids = {'configure': Transition.TRANSITION_CONFIGURE,
               'activate': Transition.TRANSITION_ACTIVATE,
               'deactivate': Transition.TRANSITION_DEACTIVATE,
               'shutdown': Transition.TRANSITION_UNCONFIGURED_SHUTDOWN}
        goal = GOAL_STATE[label]

        def reached() -> Any:
            state = self.state_of(node, 5.0)
            return (ChangeState.Response(success=True)
                    if state is not None and state.id == goal else None)

        res = self._call(ChangeState, '%s/change_state' % node,
                         ChangeState.Request(transition=Transition(id=ids[label])), timeout,
                         settled=reached)
        if res is None:
            return '%s: no answer from %s/change_state within %.0f s' % (node, node, timeout)
        if res.success:
            return None
        state = self.state_of(node, timeout)
        if state is not None and state.id == goal:    # an earlier request's answer was lost
            return None
        return '%s: %s failed (now %s; its log says why)' % (
            node, label, state.label if state is not None else 'unknown')

    def close(self) -> None:
        """Destroy the node and shut its context down."""
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)
