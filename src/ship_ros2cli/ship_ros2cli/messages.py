"""Messages as ros2cli shows them (``topic echo``), and message types by name."""

import sys
from collections import OrderedDict
from typing import Any

import yaml

from ship_ros2cli.graph import VerbError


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
