"""
CDR helpers of the recorder and the player.

:func:`decode_stamp_ns` reads the stamp of a serialized message without deserializing it (the
recorder logs states at their own sim time); :func:`message_class` imports the Python class of
a type name (the recorder's raw subscriptions, the player's publishers).
"""

import struct
from typing import Any

_STAMP = struct.Struct('<iI')


def decode_stamp_ns(data: bytes) -> int:
    """Return the leading builtin_interfaces/Time [ns] of a CDR message (a header or Clock)."""
    sec, nsec = _STAMP.unpack_from(data, 4)    # after the 4-byte encapsulation header
    return sec * 1_000_000_000 + nsec


def message_class(type_name: str) -> Any:
    """Import the Python class of ``pkg/msg/Type``."""
    import importlib
    pkg, _, name = type_name.split('/')
    return getattr(importlib.import_module('%s.msg' % pkg), name)
