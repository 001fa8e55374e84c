"""
Read the size of a serialized message before deserializing it (pure: struct only, no rclpy).

rclpy turns a nav_msgs/Path of 100,000 poses into Python objects in 11.4 s (114 us per pose,
measured on the shared 2-core machine, docs/inputs_and_gaps.md) before any callback can look
at it, so a node that must refuse a huge message fast subscribes to the serialized bytes and
reads the header and the length of the pose sequence here, in microseconds, and deserializes
only what it accepts.

CDR layout of a message that starts with a std_msgs/Header followed by a sequence (nav_msgs/
Path: ``header``, ``poses``): a 4-byte encapsulation (``00 01`` little endian, ``00 00`` big
endian, then 2 option bytes), int32 sec, uint32 nanosec, uint32 string length (with its NUL)
and the frame_id bytes, padding to 4 bytes, uint32 sequence length. Alignment counts from the
end of the encapsulation.
"""

import struct
from typing import NamedTuple


class HeaderAndCount(NamedTuple):
    """What :func:`header_and_sequence_length` reads."""

    stamp_ns: int      #: header.stamp [ns]
    frame_id: str      #: header.frame_id
    count: int         #: length of the sequence after the header (Path: the poses)


class NotCdr(ValueError):
    """The bytes are not a CDR message with a header and a sequence."""


def _byte_order(data: bytes, size: int) -> str:
    """
    Return the struct byte order ('<' or '>') of a CDR message of ``size`` payload bytes.

    :raises NotCdr: too short, or an unknown encapsulation
    """
    if len(data) < 4 + size:
        raise NotCdr('%d bytes: too short for %d bytes of payload' % (len(data), size))
    kind = data[0:2]
    if kind == b'\x00\x01':
        return '<'
    if kind == b'\x00\x00':
        return '>'
    raise NotCdr('unknown CDR encapsulation %s' % kind.hex())


def header_stamp(data: bytes) -> tuple[int, int]:
    """
    Return header.stamp (sec, nanosec) of a serialized message that starts with a Header.

    :raises NotCdr: the bytes are too short or of an unknown encapsulation
    """
    return struct.unpack_from(_byte_order(data, 8) + 'iI', data, 4)


def float64_value(data: bytes) -> float:
    """
    Return the value of a serialized std_msgs/Float64.

    :raises NotCdr: the bytes are too short or of an unknown encapsulation
    """
    return struct.unpack_from(_byte_order(data, 8) + 'd', data, 4)[0]


def header_and_sequence_length(data: bytes) -> HeaderAndCount:
    """
    Return (stamp, frame_id, sequence length) of a serialized Header-then-sequence message.

    :raises NotCdr: the bytes are too short, of an unknown encapsulation, or inconsistent
    """
    end = _byte_order(data, 12)
    body = memoryview(data)[4:]
    sec, nanosec, n_str = struct.unpack_from(end + 'iII', body, 0)
    off = 12 + n_str
    if n_str < 1 or off + 4 > len(body):
        raise NotCdr('frame_id of %d bytes does not fit in %d bytes' % (n_str, len(body)))
    frame = bytes(body[12:off - 1]).decode('utf-8', 'replace')
    off = (off + 3) & ~3
    if off + 4 > len(body):
        raise NotCdr('no sequence length after the header')
    (count,) = struct.unpack_from(end + 'I', body, off)
    return HeaderAndCount(sec * 1_000_000_000 + nanosec, frame, count)
