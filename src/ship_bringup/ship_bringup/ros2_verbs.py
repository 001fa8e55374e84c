"""
The daily ``ros2`` verbs for a pip-only install, in ros2cli's spelling and output.

``tools/ros2`` (installed as ``.venv/bin/ros2``) hands every verb but ``run`` to :func:`main`:

* ``topic list [-t]``, ``topic info [-v] TOPIC``, ``topic echo [--once] TOPIC [TYPE]``,
  ``topic hz TOPIC [--window N]``;
* ``node list``, ``node info NODE``;
* ``param list [NODE]``, ``param get NODE NAME``, ``param set NODE NAME VALUE``,
  ``param dump NODE``;
* ``service list [-t]``, ``service call SERVICE TYPE [VALUES]``;
* ``lifecycle nodes``, ``lifecycle get NODE``, ``lifecycle set NODE TRANSITION``;
* ``bag info BAG`` (our bags and any rosbag2 MCAP bag).

Output follows ros2cli (Jazzy) where a script or a person reads it: the labels of ``param get``,
the YAML of ``topic echo`` (each message then ``---``), the lines of ``topic hz``, the fields of
``bag info``. Differences, on purpose: ``param set`` that the node refuses exits 1 (ros2cli
prints the reason and exits 0); a node, topic or service that is not there exits 1 with
ros2cli's message. What is left out is listed in docs/ros_integration.md.

The graph is read by a node of its own (no daemon): the verbs that list the graph spin until
what they see has not changed for ``--spin-time`` seconds (default 3.5: a new participant may
learn of the others only from their periodic announcements, every 3 s in Fast DDS, measured:
a 1 s wait listed one node of five); those that talk to a node wait until it is in the graph and
its service answers (``--timeout``, default 5 s).
"""

import argparse
import math
import os
import statistics
import sys
import time
from collections import OrderedDict
from typing import Any

import yaml

from ship_ros.service_call import call_service

#: rcl_interfaces ParameterType -> (ros2 param get label, ParameterValue field)
PARAM_LABELS = {
    1: ('Boolean value is:', 'bool_value'), 2: ('Integer value is:', 'integer_value'),
    3: ('Double value is:', 'double_value'), 4: ('String value is:', 'string_value'),
    5: ('Byte values are:', 'byte_array_value'), 6: ('Boolean values are:', 'bool_array_value'),
    7: ('Integer values are:', 'integer_array_value'),
    8: ('Double values are:', 'double_array_value'),
    9: ('String values are:', 'string_array_value'),
}
#: Hidden topics and services (a leading underscore in a token) are not listed, as in ros2cli.
LIFECYCLE_STATES = ('unknown', 'unconfigured', 'inactive', 'active', 'finalized')


class VerbError(Exception):
    """What a verb could not do: printed on stderr, exit status 1."""


# -- messages as ros2cli shows them -------------------------------------------------------------

def _represent_ordereddict(dumper: Any, data: OrderedDict) -> Any:
    return dumper.represent_mapping('tag:yaml.org,2002:map', data.items())


yaml.add_representer(OrderedDict, _represent_ordereddict)


def message_to_ordereddict(msg: Any, truncate_length: int | None = 128) -> Any:
    """Return ``msg`` as nested OrderedDicts and lists, as rosidl_runtime_py does for echo."""
    if hasattr(msg, 'get_fields_and_field_types'):
        return OrderedDict((name, message_to_ordereddict(getattr(msg, name), truncate_length))
                           for name in msg.get_fields_and_field_types())
    if isinstance(msg, (bytes, bytearray)):
        return list(msg)
    if isinstance(msg, str):
        if truncate_length is not None and len(msg) > truncate_length:
            return msg[:truncate_length] + '...'
        return msg
    if hasattr(msg, 'tolist') and not isinstance(msg, (int, float, bool)):
        msg = msg.tolist()      # numpy arrays and scalars
    if isinstance(msg, (list, tuple)) or type(msg).__name__ == 'array':
        items = [message_to_ordereddict(v, truncate_length) for v in msg]
        if truncate_length is not None and len(items) > truncate_length:
            items = items[:truncate_length] + ['...']
        return items
    return msg


def message_to_yaml(msg: Any) -> str:
    """Return ``msg`` as ``ros2 topic echo`` prints it (block style YAML)."""
    return yaml.dump(message_to_ordereddict(msg), allow_unicode=True, width=sys.maxsize,
                     default_flow_style=False)


def message_class(type_name: str) -> Any:
    """Import ``pkg/msg/Type`` (or ``pkg/srv/Type``)."""
    import importlib
    parts = type_name.split('/')
    if len(parts) != 3:
        raise VerbError('The passed message type is invalid')
    try:
        return getattr(importlib.import_module('%s.%s' % (parts[0], parts[1])), parts[2])
    except (ImportError, AttributeError):
        raise VerbError('The message type %r is invalid' % type_name) from None


# -- a node of our own on the graph -------------------------------------------------------------

class Graph:
    """An rclpy node in a context of its own, for the verbs (like ros2cli's DirectNode)."""

    def __init__(self, spin_time: float = 3.5) -> None:
        import rclpy
        from rclpy.signals import SignalHandlerOptions
        self.rclpy = rclpy
        self.context = rclpy.Context()
        rclpy.init(args=[], context=self.context, signal_handler_options=SignalHandlerOptions.NO)
        self.node = rclpy.create_node('_ros2cli_%d' % os.getpid(), context=self.context,
                                      start_parameter_services=False)
        self.executor = rclpy.executors.SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.spin_time = spin_time

    def spin(self, seconds: float) -> None:
        """Process callbacks for ``seconds``."""
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=min(0.05, max(end - time.monotonic(), 0.0)))

    def settle(self) -> None:
        """Spin until the graph has not changed for ``spin_time`` seconds (at most 30 s)."""
        def snapshot() -> tuple:
            return (tuple(sorted(self.node.get_node_names_and_namespaces())),
                    tuple(sorted((n, tuple(t)) for n, t in self.node.get_topic_names_and_types())),
                    tuple(sorted(n for n, _t in self.node.get_service_names_and_types())))
        last, since = snapshot(), time.monotonic()
        end = since + 30.0
        while time.monotonic() - since < self.spin_time and time.monotonic() < end:
            self.spin(0.1)
            now = snapshot()
            if now != last:
                last, since = now, time.monotonic()

    def nodes(self) -> list[str]:
        """Return the full names of the nodes, sorted, ours left out."""
        me = self.node.get_fully_qualified_name()
        return sorted({(ns.rstrip('/') + '/' + n) for n, ns in
                       self.node.get_node_names_and_namespaces()} - {me})

    def call(self, srv_type: Any, name: str, request: Any, timeout: float,
             resend: bool = True, settled: Any = None) -> Any:
        """
        Call a service; VerbError when it is not there or does not answer.

        The request is sent again while no answer comes (a lost answer,
        :mod:`ship_ros.service_call`), unless ``resend`` is False.
        """
        if not self._wait_for(srv_type, name, timeout):
            raise VerbError('Waiting for service %s timed out' % name)
        res = call_service(self.node, self.spin, srv_type, name, request, timeout + 30.0,
                           resend=resend, settled=settled)
        if res is None:
            raise VerbError('no response from %s' % name)
        return res

    def _wait_for(self, srv_type: Any, name: str, timeout: float) -> bool:
        client = self.node.create_client(srv_type, name)
        try:
            end = time.monotonic() + timeout
            while not client.service_is_ready():
                if time.monotonic() > end:
                    return False
                self.spin(0.05)
            return True
        finally:
            self.node.destroy_client(client)

    def close(self) -> None:
        """Leave the graph."""
        self.executor.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.context)


def _absolute(name: str) -> str:
    return name if name.startswith('/') else '/' + name


def _hidden(name: str) -> bool:
    return any(tok.startswith('_') for tok in name.split('/') if tok)


def _print_names(names_and_types: list, hidden: bool, show_types: bool) -> None:
    """Print ``name`` or ``name [types]`` per entry, sorted, hidden names only if asked."""
    for name, types in sorted(names_and_types):
        if _hidden(name) and not hidden:
            continue
        print('%s [%s]' % (name, ', '.join(types)) if show_types else name)


def _need_node(g: Graph, node: str, timeout: float) -> str:
    name = _absolute(node)
    end = time.monotonic() + timeout
    while name not in g.nodes():
        if time.monotonic() > end:
            raise VerbError('Node not found')
        g.spin(0.1)
    return name


# -- topic ----------------------------------------------------------------------------------------

def topic_list(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 topic list [-t]``."""
    g.settle()
    _print_names(g.node.get_topic_names_and_types(), args.include_hidden_topics,
                 args.show_types)


def _qos_lines(q: Any) -> list[str]:
    def dur(d: Any) -> str:
        ns = d.nanoseconds
        return 'Infinite' if ns >= 0x7FFFFFFFFFFFFFFF or ns == 0 else '%d nanoseconds' % ns
    return ['QoS profile:',
            '  Reliability: %s' % q.reliability.name,
            '  History (Depth): %s (%d)' % (q.history.name, q.depth),
            '  Durability: %s' % q.durability.name,
            '  Lifespan: %s' % dur(q.lifespan),
            '  Deadline: %s' % dur(q.deadline),
            '  Liveliness: %s' % q.liveliness.name,
            '  Liveliness lease duration: %s' % dur(q.liveliness_lease_duration)]


def _endpoint_lines(info: Any) -> list[str]:
    gid = '.'.join('%02x' % b for b in info.endpoint_gid)
    lines = ['Node name: %s' % info.node_name, 'Node namespace: %s' % info.node_namespace,
             'Topic type: %s' % info.topic_type]
    type_hash = getattr(info, 'topic_type_hash', None)
    if type_hash is not None:
        lines.append('Topic type hash: %s' % type_hash)
    lines += ['Endpoint type: %s' % info.endpoint_type.name, 'GID: %s' % gid]
    return lines + _qos_lines(info.qos_profile) + ['']


def topic_info(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 topic info [-v] TOPIC``."""
    g.settle()
    name = _absolute(args.topic_name)
    types = dict(g.node.get_topic_names_and_types()).get(name)
    if not types:
        raise VerbError("Unknown topic '%s'" % name)
    pubs = g.node.get_publishers_info_by_topic(name)
    subs = g.node.get_subscriptions_info_by_topic(name)
    me = g.node.get_name()
    subs = [s for s in subs if s.node_name != me]
    lines = ['Type: %s' % ', '.join(types)]
    if args.verbose:
        lines += ['', 'Publisher count: %d' % len(pubs), '']
        for p in pubs:
            lines += _endpoint_lines(p)
        lines += ['Subscription count: %d' % len(subs), '']
        for s in subs:
            lines += _endpoint_lines(s)
    else:
        lines += ['Publisher count: %d' % len(pubs), 'Subscription count: %d' % len(subs)]
    print('\n'.join(lines))


def _topic_type(g: Graph, name: str, given: str | None, timeout: float) -> str:
    if given:
        return given
    end = time.monotonic() + timeout
    while True:
        types = dict(g.node.get_topic_names_and_types()).get(name)
        if types:
            if len(types) > 1:
                raise VerbError('More than one topic type for %s: %s' % (name, types))
            return types[0]
        if time.monotonic() > end:
            raise VerbError('Could not determine the type for the passed topic')
        g.spin(0.1)


def _subscription_qos(g: Graph, name: str) -> Any:
    """Pick a QoS that matches what the publishers offer (best effort if any is), as ros2cli."""
    from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
    pubs = g.node.get_publishers_info_by_topic(name)
    best_effort = any(p.qos_profile.reliability == ReliabilityPolicy.BEST_EFFORT for p in pubs)
    latched = pubs and all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                           for p in pubs)
    return QoSProfile(depth=10 if not latched else 1,
                      reliability=ReliabilityPolicy.BEST_EFFORT if best_effort
                      else ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                      else DurabilityPolicy.VOLATILE)


def topic_echo(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 topic echo [--once] TOPIC [TYPE]``: each message as YAML, then ``---``."""
    name = _absolute(args.topic_name)
    cls = message_class(_topic_type(g, name, args.message_type, args.timeout))
    count = [0]

    def show(msg: Any) -> None:
        sys.stdout.write(message_to_yaml(msg) + '---\n')
        sys.stdout.flush()
        count[0] += 1

    g.node.create_subscription(cls, name, show, _subscription_qos(g, name))
    while not (args.once and count[0]) and not (args.times and count[0] >= args.times):
        g.executor.spin_once(timeout_sec=0.1)


def topic_hz(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 topic hz TOPIC``: average rate over a window, printed every second (wall)."""
    name = _absolute(args.topic_name)
    cls = message_class(_topic_type(g, name, None, args.timeout))
    stamps: list[float] = []

    def arrived(_msg: Any) -> None:
        stamps.append(time.monotonic())
        del stamps[:-(args.window + 1)]

    g.node.create_subscription(cls, name, arrived, _subscription_qos(g, name))
    printed = 0
    next_print = time.monotonic() + 1.0
    while not (args.times and printed >= args.times):
        g.executor.spin_once(timeout_sec=0.05)
        if time.monotonic() < next_print:
            continue
        next_print += 1.0
        if len(stamps) < 2:
            continue
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        mean = sum(gaps) / len(gaps)
        print('average rate: %.3f\n\tmin: %.3fs max: %.3fs std dev: %.5fs window: %d'
              % (1.0 / mean if mean > 0 else math.inf, min(gaps), max(gaps),
                 statistics.pstdev(gaps), len(gaps)), flush=True)
        printed += 1


# -- node -----------------------------------------------------------------------------------------

def node_list(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 node list``."""
    g.settle()
    for n in g.nodes():
        if not _hidden(n) or args.all:
            print(n)


def node_info(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 node info NODE``."""
    g.settle()
    full = _need_node(g, args.node_name, args.timeout)
    ns, _, name = full.rpartition('/')
    ns = ns or '/'
    n = g.node

    def block(title: str, items: list) -> list[str]:
        return ['  %s:' % title] + ['    %s: %s' % (t, ', '.join(ty)) for t, ty in sorted(items)]

    lines = [full]
    lines += block('Subscribers', n.get_subscriber_names_and_types_by_node(name, ns))
    lines += block('Publishers', n.get_publisher_names_and_types_by_node(name, ns))
    lines += block('Service Servers', n.get_service_names_and_types_by_node(name, ns))
    lines += block('Service Clients', n.get_client_names_and_types_by_node(name, ns))
    lines += ['  Action Servers:', '', '  Action Clients:', '']
    print('\n'.join(lines))


# -- param ----------------------------------------------------------------------------------------

def _param_value_text(pv: Any) -> tuple[str, Any]:
    if pv.type == 0:
        return 'Parameter not set.', None
    label, field = PARAM_LABELS.get(pv.type, ('', ''))
    if not label:
        raise VerbError("Unknown parameter type '%s'" % pv.type)
    return label, getattr(pv, field)


def _list_params(g: Graph, node: str, timeout: float) -> list[str]:
    from rcl_interfaces.srv import ListParameters
    res = g.call(ListParameters, node + '/list_parameters', ListParameters.Request(), timeout)
    return sorted(res.result.names)


def param_list(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 param list [NODE]``."""
    if args.node_name:
        nodes = [_need_node(g, args.node_name, args.timeout)]
    else:
        g.settle()
        nodes = [n for n in g.nodes() if not _hidden(n)]
    for node in nodes:
        try:
            names = _list_params(g, node, args.timeout)
        except VerbError:
            continue
        print('%s:' % node)
        for name in names:
            print('  %s' % name)


def _get_params(g: Graph, node: str, names: list[str], timeout: float) -> list:
    from rcl_interfaces.srv import GetParameters
    res = g.call(GetParameters, node + '/get_parameters', GetParameters.Request(names=names),
                 timeout)
    return list(res.values)


def param_get(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 param get NODE NAME``: ``Double value is: 6.0``."""
    node = _need_node(g, args.node_name, args.timeout)
    values = _get_params(g, node, [args.parameter_name], args.timeout)
    if not values:
        raise VerbError('Parameter not set')
    label, value = _param_value_text(values[0])
    if args.hide_type:
        print(value)
    else:
        print(label, value) if value is not None else print(label)


def parameter_value(text: str) -> Any:
    """Return the ParameterValue ``ros2 param set`` makes of ``text`` (YAML typing)."""
    from rcl_interfaces.msg import ParameterValue
    try:
        value = yaml.safe_load(text)
    except yaml.YAMLError:
        value = text
    pv = ParameterValue()
    if isinstance(value, bool):
        pv.type, pv.bool_value = 1, value
    elif isinstance(value, int):
        pv.type, pv.integer_value = 2, value
    elif isinstance(value, float):
        pv.type, pv.double_value = 3, value
    elif isinstance(value, list) and value and all(isinstance(v, bool) for v in value):
        pv.type, pv.bool_array_value = 6, value
    elif isinstance(value, list) and value and all(
            isinstance(v, int) and not isinstance(v, bool) for v in value):
        pv.type, pv.integer_array_value = 7, value
    elif isinstance(value, list) and value and all(
            isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
        pv.type, pv.double_array_value = 8, [float(v) for v in value]
    elif isinstance(value, list) and all(isinstance(v, str) for v in value):
        pv.type, pv.string_array_value = 9, value
    else:
        pv.type, pv.string_value = 4, text
    return pv


def param_set(g: Graph, args: argparse.Namespace) -> int:
    """``ros2 param set NODE NAME VALUE``; the node's refusal exits 1 with its reason."""
    from rcl_interfaces.msg import Parameter
    from rcl_interfaces.srv import SetParameters
    node = _need_node(g, args.node_name, args.timeout)
    req = SetParameters.Request(parameters=[Parameter(name=args.parameter_name,
                                                      value=parameter_value(args.value))])
    res = g.call(SetParameters, node + '/set_parameters', req, args.timeout)
    result = res.results[0]
    if result.successful:
        print('Set parameter successful' + (': ' + result.reason if result.reason else ''))
        return 0
    print('Setting parameter failed' + (': ' + result.reason if result.reason else ''),
          file=sys.stderr)
    return 1


def _plain(pv: Any) -> Any:
    _label, value = _param_value_text(pv)
    if hasattr(value, 'tolist'):
        value = value.tolist()
    return list(value) if isinstance(value, (tuple, bytes)) or type(value).__name__ == 'array' \
        else value


def param_dump(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 param dump NODE``: the node's parameters as a parameter file (YAML)."""
    node = _need_node(g, args.node_name, args.timeout)
    names = _list_params(g, node, args.timeout)
    values = _get_params(g, node, names, args.timeout)
    params = OrderedDict((n, _plain(v)) for n, v in zip(names, values))
    print(yaml.dump(OrderedDict([(node, OrderedDict(ros__parameters=params))]),
                    default_flow_style=False, width=sys.maxsize), end='')


# -- service --------------------------------------------------------------------------------------

def service_list(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 service list [-t]``."""
    g.settle()
    _print_names(g.node.get_service_names_and_types(), args.include_hidden_services,
                 args.show_types)


def _fill(msg: Any, values: dict) -> Any:
    for key, value in values.items():
        if not hasattr(msg, key):
            raise VerbError('Failed to populate field: %r has no field %r'
                            % (type(msg).__name__, key))
        current = getattr(msg, key)
        if hasattr(current, 'get_fields_and_field_types') and isinstance(value, dict):
            _fill(current, value)
        else:
            setattr(msg, key, float(value) if isinstance(current, float) else value)
    return msg


def service_call(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 service call SERVICE TYPE [VALUES]``."""
    srv = message_class(args.service_type)
    try:
        values = yaml.safe_load(args.values) or {}
    except yaml.YAMLError as exc:
        raise VerbError('the passed value needs to be a dictionary in YAML format: %s'
                        % ' '.join(str(exc).split())) from None
    if not isinstance(values, dict):
        raise VerbError('The passed value needs to be a dictionary in YAML format')
    request = _fill(srv.Request(), values)
    name = _absolute(args.service_name)
    print('waiting for service to become available...')
    response = g.call(srv, name, request, args.timeout, resend=False)   # as ros2cli: once
    print('requester: making request: %r\n' % request)
    print('response:\n%r\n' % response)


# -- lifecycle ------------------------------------------------------------------------------------

def _lifecycle_nodes(g: Graph) -> list[str]:
    g.settle()
    out = []
    for name, types in g.node.get_service_names_and_types():
        if name.endswith('/get_state') and 'lifecycle_msgs/srv/GetState' in types:
            out.append(name[:-len('/get_state')])
    return sorted(out)


def lifecycle_nodes(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 lifecycle nodes``."""
    for n in _lifecycle_nodes(g):
        print(n)


def lifecycle_get(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 lifecycle get NODE``: ``active [3]``."""
    from lifecycle_msgs.srv import GetState
    node = _need_node(g, args.node_name, args.timeout)
    res = g.call(GetState, node + '/get_state', GetState.Request(), args.timeout)
    print('%s [%d]' % (res.current_state.label, res.current_state.id))


def lifecycle_set(g: Graph, args: argparse.Namespace) -> int:
    """``ros2 lifecycle set NODE TRANSITION``: ``Transitioning successful``."""
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState, GetAvailableTransitions, GetState
    node = _need_node(g, args.node_name, args.timeout)
    avail = g.call(GetAvailableTransitions, node + '/get_available_transitions',
                   GetAvailableTransitions.Request(), args.timeout)
    labels = {t.transition.label: t.transition.id for t in avail.available_transitions}
    if args.transition not in labels:
        raise VerbError('Unknown transition requested, available ones are:'
                        + ''.join('\n- %s [%d]' % kv for kv in sorted(labels.items())))
    goal = {t.transition.label: t.goal_state.id for t in avail.available_transitions}

    def reached() -> Any:      # a lost answer: the transition took effect already
        state = g.call(GetState, node + '/get_state', GetState.Request(), 5.0)
        ok = state.current_state.id == goal[args.transition]
        return ChangeState.Response(success=True) if ok else None

    res = g.call(ChangeState, node + '/change_state',
                 ChangeState.Request(transition=Transition(id=labels[args.transition])),
                 args.timeout, settled=reached)
    if not res.success and reached() is not None:
        res = ChangeState.Response(success=True)
    if res.success:
        print('Transitioning successful')
        return 0
    print('Transitioning failed', file=sys.stderr)
    return 1


# -- bag ------------------------------------------------------------------------------------------

def _size_text(size: float) -> str:
    units = ('B', 'KiB', 'MiB', 'GiB', 'TiB')
    i = 0
    while size >= 1024 and i < 4:
        size /= 1024.0
        i += 1
    return '%.*f %s' % (0 if i == 0 else 1, size, units[i])


def _time_text(ns: int) -> str:
    sec, frac = divmod(ns, 1_000_000_000)
    return '%s.%09d (%d.%09d)' % (time.strftime('%b %e %Y %H:%M:%S', time.localtime(sec)), frac,
                                  sec, frac)


def bag_summary(path: str) -> dict:
    """Return what ``bag info`` shows of an MCAP bag (folder or file), read from the file."""
    from mcap.reader import make_reader
    files = ([os.path.join(path, f) for f in sorted(os.listdir(path)) if f.endswith('.mcap')]
             if os.path.isdir(path) else [path])
    if not files:
        raise VerbError('No storage could be initialized from the inputs: %s has no .mcap '
                        'file' % path)
    topics: dict[str, dict] = {}
    start, end, size, count = None, None, 0, 0
    distro = ''
    for f in files:
        size += os.path.getsize(f)
        with open(f, 'rb') as fh:
            reader = make_reader(fh)
            try:
                summary = reader.get_summary()
            except Exception as exc:      # noqa: B902 - a cut file has no summary section
                summary = None
                why = exc
            if summary is None or summary.statistics is None:
                raise VerbError('%s: no summary (the bag was not closed cleanly?)%s'
                                % (f, ': %s' % why if summary is None else ''))
            st = summary.statistics
            count += st.message_count
            if st.message_count:
                start = st.message_start_time if start is None else min(start,
                                                                        st.message_start_time)
                end = st.message_end_time if end is None else max(end, st.message_end_time)
            for cid, ch in summary.channels.items():
                schema = summary.schemas.get(ch.schema_id)
                t = topics.setdefault(ch.topic, {'type': schema.name if schema else '',
                                                 'count': 0,
                                                 'format': ch.message_encoding})
                t['count'] += st.channel_message_counts.get(cid, 0)
            for rec in reader.iter_metadata():
                if rec.name == 'rosbag2':
                    distro = rec.metadata.get('ROS_DISTRO', distro)
    meta_path = os.path.join(path, 'metadata.yaml') if os.path.isdir(path) else ''
    if meta_path and os.path.isfile(meta_path):     # rosbag2 keeps the distro there
        with open(meta_path, encoding='utf-8') as f:
            info = (yaml.safe_load(f) or {}).get('rosbag2_bagfile_information', {})
        distro = info.get('ros_distro', distro) or distro
    return {'files': [os.path.basename(f) for f in files], 'size': size, 'storage': 'mcap',
            'distro': distro, 'start': start or 0, 'end': end or 0, 'count': count,
            'topics': topics}


def bag_info(g: Any, args: argparse.Namespace) -> None:
    """``ros2 bag info BAG``, as rosbag2 (Jazzy) prints it."""
    if not os.path.exists(args.bag_path):
        raise VerbError("[ERROR] [ros2bag]: Bag path '%s' does not exist!" % args.bag_path)
    s = bag_summary(args.bag_path)
    pad = ' ' * 19
    dur = s['end'] - s['start']
    lines = ['', 'Files:             ' + ('\n' + pad).join(s['files']),
             'Bag size:          ' + _size_text(s['size']),
             'Storage id:        ' + s['storage'],
             'ROS Distro:        ' + (s['distro'] or 'unknown'),
             'Duration:          %d.%09ds' % divmod(dur, 1_000_000_000),
             'Start:             ' + _time_text(s['start']),
             'End:               ' + _time_text(s['end']),
             'Messages:          %d' % s['count']]
    topic_lines = ['Topic: %s | Type: %s | Count: %d | Serialization Format: %s'
                   % (name, t['type'], t['count'], t['format'])
                   for name, t in sorted(s['topics'].items())]
    lines.append('Topic information: ' + ('\n' + pad).join(topic_lines))
    lines += ['Service:           0', 'Service information: ']
    print('\n'.join(lines))


# -- command line ---------------------------------------------------------------------------------

def parser() -> argparse.ArgumentParser:
    """Build the verbs' command line, with ros2cli's names."""
    ap = argparse.ArgumentParser(prog='ros2')
    cmds = ap.add_subparsers(dest='command', required=True)

    def verb(group: Any, name: str, func: Any, graph: bool = True) -> argparse.ArgumentParser:
        p = group.add_parser(name)
        p.set_defaults(func=func, graph=graph)
        p.add_argument('--spin-time', type=float, default=3.5,
                       help='seconds the graph must stay unchanged before it is listed')
        p.add_argument('--timeout', type=float, default=5.0,
                       help='seconds to wait for a node, topic or service')
        return p

    topic = cmds.add_parser('topic').add_subparsers(dest='verb', required=True)
    p = verb(topic, 'list', topic_list)
    p.add_argument('-t', '--show-types', action='store_true')
    p.add_argument('--include-hidden-topics', action='store_true')
    p = verb(topic, 'info', topic_info)
    p.add_argument('topic_name')
    p.add_argument('-v', '--verbose', action='store_true')
    p = verb(topic, 'echo', topic_echo)
    p.add_argument('topic_name')
    p.add_argument('message_type', nargs='?')
    p.add_argument('--once', action='store_true')
    p.add_argument('--times', type=int, default=0)
    p = verb(topic, 'hz', topic_hz)
    p.add_argument('topic_name')
    p.add_argument('--window', '-w', type=int, default=10000)
    p.add_argument('--times', type=int, default=0, help='stop after this many reports')

    node = cmds.add_parser('node').add_subparsers(dest='verb', required=True)
    p = verb(node, 'list', node_list)
    p.add_argument('-a', '--all', action='store_true')
    p = verb(node, 'info', node_info)
    p.add_argument('node_name')

    param = cmds.add_parser('param').add_subparsers(dest='verb', required=True)
    p = verb(param, 'list', param_list)
    p.add_argument('node_name', nargs='?')
    p = verb(param, 'get', param_get)
    p.add_argument('node_name')
    p.add_argument('parameter_name')
    p.add_argument('--hide-type', action='store_true')
    p = verb(param, 'set', param_set)
    p.add_argument('node_name')
    p.add_argument('parameter_name')
    p.add_argument('value')
    p = verb(param, 'dump', param_dump)
    p.add_argument('node_name')

    service = cmds.add_parser('service').add_subparsers(dest='verb', required=True)
    p = verb(service, 'list', service_list)
    p.add_argument('-t', '--show-types', action='store_true')
    p.add_argument('--include-hidden-services', action='store_true')
    p = verb(service, 'call', service_call)
    p.add_argument('service_name')
    p.add_argument('service_type')
    p.add_argument('values', nargs='?', default='{}')

    lifecycle = cmds.add_parser('lifecycle').add_subparsers(dest='verb', required=True)
    verb(lifecycle, 'nodes', lifecycle_nodes)
    p = verb(lifecycle, 'get', lifecycle_get)
    p.add_argument('node_name')
    p = verb(lifecycle, 'set', lifecycle_set)
    p.add_argument('node_name')
    p.add_argument('transition')

    bag = cmds.add_parser('bag').add_subparsers(dest='verb', required=True)
    p = verb(bag, 'info', bag_info, graph=False)
    p.add_argument('bag_path')
    return ap


VERBS = ('topic', 'node', 'param', 'service', 'lifecycle', 'bag')


def main(argv: list[str] | None = None) -> int:
    """Run one verb; exit status 0, or 1 with the reason on stderr."""
    args = parser().parse_args(argv)
    g = Graph(args.spin_time) if args.graph else None
    try:
        status = args.func(g, args)
        return int(status or 0)
    except VerbError as exc:
        print(str(exc), file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        return 0
    finally:
        if g is not None:
            g.close()


if __name__ == '__main__':
    sys.exit(main())
