"""
CDR helpers of the recorder and the player.

:func:`decode_stamp_ns` reads the stamp of a serialized message without deserializing it (the
recorder logs states at their own sim time); :func:`message_class` imports the Python class of
a type name (the recorder's raw subscriptions, the player's publishers).
"""

from typing import Any

from ship_common.cdr_peek import header_stamp


def decode_stamp_ns(data: bytes) -> int:
    """
    Return the leading builtin_interfaces/Time [ns] of a CDR message (a header or Clock).

    :raises ship_common.cdr_peek.NotCdr: too short, or an unknown encapsulation
    """
    sec, nsec = header_stamp(data)      # after the 4-byte encapsulation header
    return sec * 1_000_000_000 + nsec


def message_class(type_name: str) -> Any:
    """Import the Python class of ``pkg/msg/Type``."""
    import importlib
    pkg, _, name = type_name.split('/')
    return getattr(importlib.import_module('%s.msg' % pkg), name)
