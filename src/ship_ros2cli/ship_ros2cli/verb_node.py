"""``ros2 node``: list, info."""

import argparse
from typing import Any

from ship_ros2cli.graph import Graph, hidden, need_node


def node_list(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 node list``."""
    g.settle()
    for n in g.nodes():
        if not hidden(n) or args.all:
            print(n)


def node_info(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 node info NODE``."""
    g.settle()
    full = need_node(g, args.node_name, args.timeout)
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


def add_verbs(cmds: Any, verb: Any) -> None:
    """Add the ``node`` verbs to the command line (``verb``: :func:`ship_ros2cli.cli.verb`)."""
    node = cmds.add_parser('node').add_subparsers(dest='verb', required=True)
    p = verb(node, 'list', node_list)
    p.add_argument('-a', '--all', action='store_true')
    p = verb(node, 'info', node_info)
    p.add_argument('node_name')
