"""
rclpy helpers shared by the nodes: parameters from specs, diagnostics, the main function.

Parameters: every field of a core's params dataclass (and of a node's own settings dataclass)
is declared with a ParameterDescriptor carrying the description, unit and range of its
:class:`ship_common.params.Spec`. Values from ``--params-file`` are validated at start-up (a bad
one ends the node with a clear message and exit code 2); at run time the pre-set check refuses
bad values with ``SetParametersResult(successful=False, reason=...)`` and the post-set callback
swaps the new validated object in one step (validate, then apply). A field whose Spec is
``read_only`` (read once at start-up) is declared read-only: rclpy refuses a run-time change
("Trying to set a read-only parameter"), and its description says so. A whole number for a
float parameter is taken as that float, from ``--params-file``/``-p`` and at run time (rclpy
alone refuses ``delta: 6`` for a double parameter).
"""

import dataclasses
import difflib
import json
import os
import sys
import weakref
from typing import Any, Callable, Generic, TypeVar

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType, SetParametersResult)
from rclpy.clock import Clock, ClockType
from rclpy.event_handler import PublisherEventCallbacks, SubscriptionEventCallbacks
from rclpy.exceptions import InvalidParameterTypeException, ParameterException
from rclpy.exceptions import ParameterNotDeclaredException
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String

from ship_common import interrupts
from ship_ros.executor import LeanExecutor
from ship_common.params import check_value, coerce, ParameterError, Spec
from ship_common.scenario import read_yaml, SHARED_KEY

T = TypeVar('T')

OK = DiagnosticStatus.OK
WARN = DiagnosticStatus.WARN
ERROR = DiagnosticStatus.ERROR
STEADY = ClockType.STEADY_TIME


def _descriptor(name: str, default: Any, spec: Spec) -> ParameterDescriptor:
    d = ParameterDescriptor(name=name, description=spec.text(), read_only=spec.read_only)
    if isinstance(default, bool):
        d.type = ParameterType.PARAMETER_BOOL
    elif isinstance(default, int):
        d.type = ParameterType.PARAMETER_INTEGER
        if spec.low is not None and spec.high is not None:
            d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                            step=1)]
    elif isinstance(default, float):
        d.type = ParameterType.PARAMETER_DOUBLE
        if spec.low is not None and spec.high is not None:
            d.floating_point_range = [FloatingPointRange(
                from_value=float(spec.low), to_value=float(spec.high), step=0.0)]
    elif isinstance(default, str):
        d.type = ParameterType.PARAMETER_STRING
        if spec.choices:
            d.additional_constraints = 'one of: ' + ', '.join(spec.choices)
    elif isinstance(default, tuple):
        d.type = ParameterType.PARAMETER_DOUBLE_ARRAY
        if spec.low is not None or spec.high is not None:
            d.additional_constraints = 'each value in [%s, %s]' % (spec.low, spec.high)
    return d


def _to_python(param: Parameter, default: Any) -> Any:
    if param.type_ == Parameter.Type.NOT_SET:
        return default
    return coerce(param.value, default)


#: node -> {parameter: default} of every ParamBinding field on it: one pre-set callback per
#: node converts the types (rclpy hands every pre-set callback the whole list and joins what
#: they return, so one callback per binding would duplicate the parameters).
_TYPED: 'weakref.WeakKeyDictionary[Node, dict[str, Any]]' = weakref.WeakKeyDictionary()
#: node -> its ParamBindings in creation order (a managed node drops those of a failed configure)
_BINDINGS: 'weakref.WeakKeyDictionary[Node, list]' = weakref.WeakKeyDictionary()


def binding_count(node: Node) -> int:
    """Return how many ParamBindings ``node`` has."""
    return len(_BINDINGS.get(node, []))


def drop_bindings(node: Node, since: int) -> None:
    """Remove the set-callbacks of the bindings made after the first ``since`` ones."""
    bindings = _BINDINGS.get(node, [])
    for b in bindings[since:]:
        node.remove_on_set_parameters_callback(b._validate)
        node.remove_post_set_parameters_callback(b._apply)
    del bindings[since:]


def _to_ros(value: Any) -> Any:
    return list(value) if isinstance(value, tuple) else value


def _coerce_types(node: Node, params: list[Parameter]) -> list[Parameter]:
    defaults = _TYPED.get(node, {})
    out = []
    for p in params:
        if p.name in defaults and p.type_ != Parameter.Type.NOT_SET:
            value = _to_ros(coerce(p.value, defaults[p.name]))
            if Parameter.Type.from_parameter_value(value) != p.type_:
                p = Parameter(p.name, value=value)
        out.append(p)
    return out


def _declare(node: Node, name: str, default: Any, spec: Spec) -> Parameter:
    """Declare one parameter; an int given for a float one is taken as that float."""
    if node.has_parameter(name):     # a managed node's second configure: the value set since
        return node.get_parameter(name)
    desc = _descriptor(name, default, spec)
    if isinstance(default, tuple) and not default:
        value: Any = Parameter.Type.DOUBLE_ARRAY
    else:
        value = _to_ros(default)
    try:
        return node.declare_parameter(name, value, desc)
    except InvalidParameterTypeException:
        # rclpy keeps the --params-file / -p values in Node._parameter_overrides only.
        given = getattr(node, '_parameter_overrides', {}).get(name)
        if given is None:
            raise
        fixed = coerce(given.value, default)
        check_value(name, fixed, default, spec)    # a clear reason for what cannot be taken
        if type(fixed) is not type(default):
            raise
        return node.declare_parameter(name, _to_ros(fixed), desc, ignore_override=True)


class ParamBinding(Generic[T]):
    """
    Declares a params dataclass's fields on a node and keeps a validated instance.

    ``binding.value`` is the current validated object; ``on_change(new)`` is called after a
    successful run-time change.
    """

    def __init__(self, node: Node, cls: type[T],
                 on_change: Callable[[T], None] | None = None,
                 check: Callable[[T], None] | None = None) -> None:
        self.node = node
        self.cls = cls
        self.on_change = on_change
        self.check = check
        self._fields = {f.name: f for f in dataclasses.fields(cls)}
        if node not in _TYPED:
            _TYPED[node] = {}
            node.add_pre_set_parameters_callback(lambda ps: _coerce_types(node, ps))
        _TYPED[node].update({n: f.default for n, f in self._fields.items()})
        values = {}
        for name, f in self._fields.items():
            p = _declare(node, name, f.default, f.metadata['spec'])
            values[name] = _to_python(p, f.default)
        self.value: T = self._build(values)
        self._pending: T | None = None
        node.add_on_set_parameters_callback(self._validate)
        node.add_post_set_parameters_callback(self._apply)
        _BINDINGS.setdefault(node, []).append(self)

    def _build(self, values: dict[str, Any]) -> T:
        obj = self.cls(**values)
        if self.check is not None:
            self.check(obj)
        return obj

    def _validate(self, params: list[Parameter]) -> SetParametersResult:
        mine = [p for p in params if p.name in self._fields]
        if not mine:
            return SetParametersResult(successful=True)
        values = {f: getattr(self.value, f) for f in self._fields}
        for p in mine:
            values[p.name] = _to_python(p, self._fields[p.name].default)
        try:
            self._pending = self._build(values)
        except ParameterError as exc:
            self._pending = None
            return SetParametersResult(successful=False, reason=str(exc))
        except (TypeError, ValueError) as exc:
            self._pending = None
            return SetParametersResult(successful=False, reason='%s' % exc)
        return SetParametersResult(successful=True)

    def _apply(self, params: list[Parameter]) -> None:
        if self._pending is None or not any(p.name in self._fields for p in params):
            return
        self.value, self._pending = self._pending, None
        if self.on_change is not None:
            self.on_change(self.value)


#: The command line the node process was started with (run_node); None in-process.
_ARGS: list[str] | None = None


def _ros_args(argv: list[str]) -> tuple[list[str], list[str]]:
    """Return (``-p`` parameter names, ``--params-file`` paths) of a command line's ros-args."""
    names: list[str] = []
    files: list[str] = []
    inside = False
    it = iter(argv)
    for tok in it:
        if tok == '--ros-args':
            inside = True
        elif tok == '--':
            inside = False
        elif inside and tok in ('-p', '--param'):
            names.append(next(it, '').split(':=', 1)[0])
        elif inside and tok == '--params-file':
            files.append(next(it, ''))
    return names, files


def _own_sections(node: Node, doc: Any) -> list[dict]:
    """Return the ros__parameters of the sections of a params file that name ``node``."""
    fqn = node.get_fully_qualified_name()
    names = {fqn, fqn.lstrip('/'), node.get_name(), '/' + node.get_name()}
    out = []
    if isinstance(doc, dict):
        for section, body in doc.items():
            if str(section) in names and str(section) != SHARED_KEY and isinstance(body, dict):
                params = body.get('ros__parameters')
                if isinstance(params, dict):
                    out.append(params)
    return out


def _flat(prefix: str, values: dict) -> list[str]:
    """Return the dotted parameter names of a (nested) ros__parameters mapping."""
    out = []
    for k, v in values.items():
        name = '%s%s' % (prefix, k)
        out.extend(_flat(name + '.', v) if isinstance(v, dict) else [name])
    return out


def did_you_mean(name: str, candidates: list[str]) -> str:
    """Return ' (did you mean X?)' for the closest candidate, or ''."""
    close = difflib.get_close_matches(name, sorted(candidates), n=1)
    return ' (did you mean %s?)' % close[0] if close else ''


def unknown_parameters(node: Node, argv: list[str] | None = None) -> list[str]:
    """
    Return the parameters given to ``node`` on its command line that it does not declare.

    Counted: ``-p NAME:=VALUE`` and the keys of the ``--params-file`` sections that name the
    node (``ship_sim``, ``/ship_sim``, ``/NS/ship_sim``); the shared ``/**`` section is read by
    every node, each taking its own keys, and is not counted. ``argv``: the process's command
    line (default: the one :func:`run_node` was given; none in-process).
    """
    argv = _ARGS if argv is None else argv
    if not argv:
        return []
    names, files = _ros_args(argv)
    for path in files:
        try:
            with open(path, encoding='utf-8') as f:
                doc = read_yaml(f)
        except Exception:  # noqa: B902 - rcl has read it; what we cannot is not counted
            continue
        for params in _own_sections(node, doc):
            names.extend(_flat('', params))
    declared = set(node._parameters)
    return [n for n in dict.fromkeys(names) if n and n not in declared
            and not n.startswith('qos_overrides.')]


def refuse_unknown_parameters(node: Node, argv: list[str] | None = None) -> None:
    """
    Raise ParameterError naming the first parameter of the command line the node lacks.

    As run_mission refuses a scenario key that no node reads, with a did-you-mean.
    """
    unknown = unknown_parameters(node, argv)
    if unknown:
        name = unknown[0]
        raise ParameterError(name, 'not a parameter of %s%s'
                             % (node.get_fully_qualified_name(),
                                did_you_mean(name, list(node._parameters))))


def undeclared(node: Node, params: list[Parameter]) -> None:
    """
    Raise ParameterNotDeclaredException naming the parameters ``node`` does not declare.

    rclpy's own check names none (``undeclared parameter(s): []``: it lists a generator it
    has already consumed); ``ros2 param set /node nosuch 1.0`` gets this reason instead.
    """
    missing = [p.name for p in params if p.name not in node._parameters]
    if missing and not node._allow_undeclared_parameters:
        exc = ParameterNotDeclaredException(missing)
        Exception.__init__(exc, '%s: not a parameter of %s%s' % (
            ', '.join(missing), node.get_fully_qualified_name(),
            did_you_mean(missing[0], list(node._parameters))))
        raise exc


def _fmt(v: Any) -> str:
    if isinstance(v, float):
        return '%.6g' % v
    return str(v)


#: QoS of the latched topics (/path, /mission_complete, /recorder_ready): late joiners get
#: the last message.
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)

#: QoS of the suite's services (``~/pause``, ``~/resume``): rclpy's default keeps the last 10
#: requests, so a burst of 100 got 10 answers and 90 callers waited forever. Each request is
#: answered in well under a millisecond; 1000 kept requests answer every request of a burst
#: of up to 1000 (a client should use the same depth for its responses).
SERVICE_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)

#: History depth of the per-step publishers. The bag recorder is not part of the lockstep
#: loop: under CPU load it may fall behind, and a reliable keep-last writer drops what a slow
#: reader has not acknowledged once its history is full (docs/benchmarks.md has the losses a
#: shallow history gave). 1000 steps is 100 s of sim time of slack, about 0.7 MB per publisher.
STEP_DEPTH = 1000


def fast_publisher(node: Node, msg_type: Any, topic: str, qos: Any = STEP_DEPTH) -> Any:
    """
    Create a per-step publisher: deep history, no default QoS-event handlers.

    Each handler is a waitable the executor re-adds to its wait set on every spin; on the
    per-step topics they cost more than the rest of a node's work (measured with cProfile).
    """
    pub = node.create_publisher(msg_type, topic, qos, event_callbacks=PublisherEventCallbacks(
        use_default_callbacks=False))
    MatchedReport.of(node).add(topic, pub)
    return pub


#: Where every node says how many subscriptions each of its per-step publishers has matched.
MATCHED_TOPIC = 'step_matched'   # relative: /NS/step_matched in a namespace
#: Steady-clock period [s] of the check (a message only when a count changed).
MATCHED_PERIOD = 0.1


class MatchedReport:
    """
    The matched-subscription counts of a node's per-step publishers, on /step_matched.

    DDS discovery is asymmetric: a subscription can see a publisher before that publisher has
    matched it, and what is sent in between is lost. Only the publisher knows whom it has
    matched, so each node says it (std_msgs/String, JSON ``{"node": "/name", "matched":
    {"/topic": n}}``, latched, sent when a count changes): the bag recorder is ready only
    once every per-step publisher has matched every subscription of its topic.
    """

    def __init__(self, node: Node) -> None:
        self.node = node
        self.pubs: dict[str, Any] = {}
        self.last: dict[str, int] | None = None
        self.pub = node.create_publisher(String, MATCHED_TOPIC, LATCHED)
        node.create_timer(MATCHED_PERIOD, self.check, clock=Clock(clock_type=STEADY))

    @classmethod
    def of(cls, node: Node) -> 'MatchedReport':
        """Return the node's report, made at its first per-step publisher."""
        rep = getattr(node, '_vf_matched_report', None)
        if rep is None:
            rep = cls(node)
            node._vf_matched_report = rep
        return rep

    def add(self, topic: str, pub: Any) -> None:
        """Report ``pub`` (a publisher of ``topic``) too; say so at once."""
        self.pubs[topic] = pub
        self.check()

    def check(self) -> None:
        """Publish the counts when one changed (timer)."""
        counts = {p.topic_name: p.get_subscription_count() for p in self.pubs.values()}
        if counts != self.last:
            self.last = counts
            self.pub.publish(String(data=json.dumps(
                {'node': self.node.get_fully_qualified_name(), 'matched': counts},
                sort_keys=True)))


def fast_subscription(node: Node, msg_type: Any, topic: str, callback: Callable,
                      qos: Any = 10) -> Any:
    """Create a subscription without rclpy's default QoS-event handlers (see above)."""
    return node.create_subscription(msg_type, topic, callback, qos,
                                    event_callbacks=SubscriptionEventCallbacks(
                                        use_default_callbacks=False))


class Diagnostics:
    """
    One DiagnosticStatus per node on diagnostics, published about 1 Hz (steady clock).

    The topic name is relative (``/NS/diagnostics`` under ``-r __ns:=/NS``). ``set_extra``
    adds a status of its own beside the node's (``<name>: <part>``, e.g. the QoS watch's).
    """

    def __init__(self, node: Node, name: str, period: float = 1.0) -> None:
        self.node = node
        self.name = name
        self.pub = node.create_publisher(DiagnosticArray, 'diagnostics', 10)
        self.level: bytes = OK
        self.message = 'starting'
        self.values: dict[str, Any] = {}
        self.extra: dict[str, tuple[bytes, str, dict[str, Any]]] = {}
        self.timer = node.create_timer(period, self.publish, clock=Clock(clock_type=STEADY))

    def set(self, level: bytes, message: str, **values: Any) -> None:
        """Set the status; values are shown as key/value pairs."""
        self.level = level
        self.message = message
        self.values.update(values)   # formatted only when published (hot path)

    def publish(self) -> None:
        """Publish the current status now."""
        msg = DiagnosticArray()
        msg.header.stamp = self.node.get_clock().now().to_msg()
        st = DiagnosticStatus(level=self.level, name=self.name, message=self.message,
                              hardware_id=self.node.get_fully_qualified_name())
        st.values = [KeyValue(key=k, value=_fmt(v)) for k, v in sorted(self.values.items())]
        msg.status = [st]
        for part, (level, message, values) in sorted(self.extra.items()):
            msg.status.append(DiagnosticStatus(
                level=level, name='%s: %s' % (self.name.split(':')[0], part), message=message,
                hardware_id=st.hardware_id,
                values=[KeyValue(key=k, value=_fmt(v)) for k, v in sorted(values.items())]))
        self.pub.publish(msg)

    def set_extra(self, part: str, level: bytes, message: str, **values: Any) -> None:
        """Set the extra status ``part`` (replaces its values)."""
        self.extra[part] = (level, message, values)


def make_executor(context: Any = None) -> Any:
    """
    Return the executor the nodes spin in: :class:`ship_ros.executor.LeanExecutor`.

    ``VF_EXECUTOR=rclpy`` picks rclpy's SingleThreadedExecutor instead (to compare). rclpy
    7.1.6's experimental EventsExecutor was measured and rejected: our nodes spun at 100 % CPU
    under it without starting and ignored SIGINT.
    """
    if os.environ.get('VF_EXECUTOR') == 'rclpy':
        return SingleThreadedExecutor(context=context)
    return LeanExecutor(context=context)


def run_node(factory: Callable[[], Node], args: list[str] | None = None) -> int:
    """
    Start a node, spin it until SIGINT or shutdown, and clean up (ros2/demos style).

    A parameter refused at start-up ends the node with exit code 2 and the reason on stderr,
    and so does a parameter of its own command line that it does not declare
    (:func:`refuse_unknown_parameters`) and a params file rcl cannot read.
    SIGINT or SIGTERM at any moment (start-up, spin, clean-up) ends it with exit code 0 and no
    traceback, whatever exception the signal raised where it landed
    (:mod:`ship_common.interrupts`; rclpy's message conversion turns it into a RuntimeError).
    """
    # Before rclpy.init, whose C handler calls this one; it also restores a SIGINT inherited
    # as ignored (a non-interactive shell's background job), so that SIGINT always stops us.
    interrupts.install()
    try:
        return _run_node(factory, args)
    except BaseException:  # noqa: B902 - after a signal, any exception is the signal's doing
        if interrupts.signal_seen() is None:
            raise
        rclpy.try_shutdown()
        return 0


def _run_node(factory: Callable[[], Node], args: list[str] | None) -> int:
    global _ARGS
    _ARGS = list(sys.argv if args is None else args)
    try:
        rclpy.init(args=args)
    except _rclpy.RCLError as exc:      # e.g. a params file rcl cannot parse
        print('cannot start: %s' % ' '.join(str(exc).split()), file=sys.stderr)
        return 2
    node = None
    try:
        node = factory()
        if not hasattr(node, 'configured'):    # a managed node checks at its configure
            refuse_unknown_parameters(node)
    except (ParameterError, ParameterException) as exc:
        # ours (core validation) or rclpy's (descriptor range or type) at declaration
        print('parameter refused: %s' % ' '.join(str(exc).split()), file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    executor = make_executor()
    executor.add_node(node)
    profile_dir = os.environ.get('VF_PROFILE_DIR')   # developers: cProfile of the spin
    profiler = None
    if profile_dir:
        import cProfile
        profiler = cProfile.Profile()
        profiler.enable()
    try:
        executor.spin()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if profiler is not None:
            profiler.disable()
            profiler.dump_stats(os.path.join(profile_dir, node.get_name() + '.prof'))
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
