"""The verbs' command line, with ros2cli's names, and the entry point ``tools/ros2`` calls."""

import argparse
import sys
from typing import Any

from ship_ros2cli import verb_bag, verb_lifecycle, verb_node, verb_param, verb_service, verb_topic
from ship_ros2cli.graph import Graph, VerbError

#: The verb groups, each a module of its own (ros2cli: a package per group).
GROUPS = (verb_topic, verb_node, verb_param, verb_service, verb_lifecycle, verb_bag)
VERBS = ('topic', 'node', 'param', 'service', 'lifecycle', 'bag')


def verb(group: Any, name: str, func: Any, graph: bool = True) -> argparse.ArgumentParser:
    """Add verb ``name`` (run by ``func(graph, args)``) to ``group`` with the common options."""
    p = group.add_parser(name)
    p.set_defaults(func=func, graph=graph)
    p.add_argument('--spin-time', type=float, default=3.5,
                   help='seconds the graph must stay unchanged before it is listed')
    p.add_argument('--timeout', type=float, default=5.0,
                   help='seconds to wait for a node, topic or service')
    return p


def parser() -> argparse.ArgumentParser:
    """Build the verbs' command line, with ros2cli's names."""
    ap = argparse.ArgumentParser(prog='ros2')
    cmds = ap.add_subparsers(dest='command', required=True)
    for group in GROUPS:
        group.add_verbs(cmds, verb)
    return ap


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
