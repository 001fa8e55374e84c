"""``ros2 lifecycle``: nodes, get, set."""

import argparse
import sys
from typing import Any

from ship_ros2cli.graph import Graph, need_node, VerbError

#: The primary lifecycle states by id.
LIFECYCLE_STATES = ('unknown', 'unconfigured', 'inactive', 'active', 'finalized')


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
    node = need_node(g, args.node_name, args.timeout)
    res = g.call(GetState, node + '/get_state', GetState.Request(), args.timeout)
    print('%s [%d]' % (res.current_state.label, res.current_state.id))


def lifecycle_set(g: Graph, args: argparse.Namespace) -> int:
    """``ros2 lifecycle set NODE TRANSITION``: ``Transitioning successful``."""
    from lifecycle_msgs.msg import Transition
    from lifecycle_msgs.srv import ChangeState, GetAvailableTransitions, GetState
    node = need_node(g, args.node_name, args.timeout)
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


def add_verbs(cmds: Any, verb: Any) -> None:
    """Add the ``lifecycle`` verbs to the command line (``verb``: ship_ros2cli.cli.verb)."""
    lifecycle = cmds.add_parser('lifecycle').add_subparsers(dest='verb', required=True)
    verb(lifecycle, 'nodes', lifecycle_nodes)
    p = verb(lifecycle, 'get', lifecycle_get)
    p.add_argument('node_name')
    p = verb(lifecycle, 'set', lifecycle_set)
    p.add_argument('node_name')
    p.add_argument('transition')
