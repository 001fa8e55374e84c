"""cdr_peek's field readers on messages rclpy serialized, and on bytes that are not CDR."""

import struct

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64

from ship_common.cdr_peek import float64_value, header_stamp, NotCdr
from ship_common.timeutil import to_seconds


def test_the_stamp_of_a_serialized_odometry():
    msg = Odometry()
    msg.header.stamp.sec, msg.header.stamp.nanosec = 195, 200_000_000
    msg.header.frame_id = 'map'
    msg.pose.pose.position.x = 12.5
    data = serialize_message(msg)
    assert header_stamp(data) == (195, 200_000_000)
    assert to_seconds(*header_stamp(data)) == to_seconds(195, 200_000_000)


def test_the_value_of_a_serialized_float64():
    for value in (0.0, -1.2345678901234567, 1e300, float('inf')):
        assert float64_value(serialize_message(Float64(data=value))) == value


def test_big_endian_bytes_are_read_in_their_order():
    assert header_stamp(b'\x00\x00\x00\x00' + struct.pack('>iI', -3, 7)) == (-3, 7)
    assert float64_value(b'\x00\x00\x00\x00' + struct.pack('>d', 2.5)) == 2.5


@pytest.mark.parametrize('data', [b'', b'\x00\x01\x00\x00\x01', b'\x07\x07\x00\x00' + bytes(8)])
def test_bytes_that_are_not_such_a_message_are_refused(data):
    with pytest.raises(NotCdr):
        header_stamp(data)
    with pytest.raises(NotCdr):
        float64_value(data)
