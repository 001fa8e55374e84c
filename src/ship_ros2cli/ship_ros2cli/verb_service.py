"""``ros2 service``: list, call."""

import argparse
from typing import Any

import yaml

from ship_ros2cli.graph import absolute, Graph, print_names, VerbError
from ship_ros2cli.messages import message_class


def service_list(g: Graph, args: argparse.Namespace) -> None:
    """``ros2 service list [-t]``."""
    g.settle()
    print_names(g.node.get_service_names_and_types(), args.include_hidden_services,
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
    name = absolute(args.service_name)
    print('waiting for service to become available...')
    response = g.call(srv, name, request, args.timeout, resend=False)   # as ros2cli: once
    print('requester: making request: %r\n' % request)
    print('response:\n%r\n' % response)


def add_verbs(cmds: Any, verb: Any) -> None:
    """Add the ``service`` verbs to the command line (``verb``: :func:`ship_ros2cli.cli.verb`)."""
    service = cmds.add_parser('service').add_subparsers(dest='verb', required=True)
    p = verb(service, 'list', service_list)
    p.add_argument('-t', '--show-types', action='store_true')
    p.add_argument('--include-hidden-services', action='store_true')
    p = verb(service, 'call', service_call)
    p.add_argument('service_name')
    p.add_argument('service_type')
    p.add_argument('values', nargs='?', default='{}')
