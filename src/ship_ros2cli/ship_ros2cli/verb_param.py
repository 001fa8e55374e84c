"""``ros2 param``: list, get, set, dump."""

import argparse
import sys
from collections import OrderedDict
from typing import Any

import yaml

from ship_ros2cli.graph import Graph, hidden, need_node, VerbError

#: rcl_interfaces ParameterType -> (ros2 param get label, ParameterValue field)
PARAM_LABELS = {
    1: ('Boolean value is:', 'bool_value'), 2: ('Integer value is:', 'integer_value'),
    3: ('Double value is:', 'double_value'), 4: ('String value is:', 'string_value'),
    5: ('Byte values are:', 'byte_array_value'), 6: ('Boolean values are:', 'bool_array_value'),
    7: ('Integer values are:', 'integer_array_value'),
    8: ('Double values are:', 'double_array_value'),
    9: ('String values are:', 'string_array_value'),
}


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
        nodes = [need_node(g, args.node_name, args.timeout)]
    else:
        g.settle()
        nodes = [n for n in g.nodes() if not hidden(n)]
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
    node = need_node(g, args.node_name, args.timeout)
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
    node = need_node(g, args.node_name, args.timeout)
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
    node = need_node(g, args.node_name, args.timeout)
    names = _list_params(g, node, args.timeout)
    values = _get_params(g, node, names, args.timeout)
    params = OrderedDict((n, _plain(v)) for n, v in zip(names, values))
    print(yaml.dump(OrderedDict([(node, OrderedDict(ros__parameters=params))]),
                    default_flow_style=False, width=sys.maxsize), end='')


def add_verbs(cmds: Any, verb: Any) -> None:
    """Add the ``param`` verbs to the command line (``verb``: :func:`ship_ros2cli.cli.verb`)."""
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
