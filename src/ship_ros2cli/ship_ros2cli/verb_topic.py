"""``ros2 topic``: list, info, echo, hz."""

import argparse
import math
import statistics
import sys
import time
from typing import Any

from ship_ros2cli.graph import absolute, Graph, print_names, VerbError
from ship_ros2cli.messages import message_class, message_to_yaml


def topic_list(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 topic list [-t]``."""
    g.settle()
    print_names(g.node.get_topic_names_and_types(), args.include_hidden_topics,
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
    name = absolute(args.topic_name)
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
    name = absolute(args.topic_name)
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
    name = absolute(args.topic_name)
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


def add_verbs(cmds: Any, verb: Any) -> None:
    """Add the ``topic`` verbs to the command line (``verb``: :func:`ship_ros2cli.cli.verb`)."""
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
