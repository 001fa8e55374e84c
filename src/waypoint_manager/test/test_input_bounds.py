"""
Bounded inputs of the waypoint manager, refused fast with the reason (evidence, no timing).

The times are printed (``pytest -s``), never asserted: a refusal is proven by its verdict on
/waypoints_verdict and by the old path staying, with a deadline only a hang reaches.
"""

import array
import time

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Path
from rcl_interfaces.msg import Parameter as ParameterMsg, ParameterType, ParameterValue
from rcl_interfaces.srv import SetParameters
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message, serialize_message

from ship_common.cdr_peek import header_and_sequence_length, NotCdr
from ship_ros.node_support import LATCHED
from ship_common.params import ParameterError
from ship_ros.ros_conversions import fill_path
from waypoint_manager import diag_keys as K
from waypoint_manager.path import PathParams, waypoints_verdict

DEADLINE = 60.0      # [s] only a hang reaches it


def _values(status):
    return {kv.key: kv.value for kv in status.values}


def huge_path_bytes(n, stamp_ns=7_000_000_123, frame='map'):
    """
    A serialized nav_msgs/Path of ``n`` = 1 + 1000 k poses, built from bytes (a message is slow).

    The first pose, then a block of 1000 serialized poses repeated k times (the block keeps
    the 8-byte alignment, so each copy is laid out exactly as the serializer would).
    """
    assert (n - 1) % 1000 == 0
    one = serialize_message(fill_path(Path(), [(0.0, 0.0)], frame, stamp_ns))
    many = serialize_message(fill_path(Path(), [(float(k), 0.0) for k in range(1001)], frame,
                                       stamp_ns))
    head = header_and_sequence_length(one)
    assert head.count == 1 and head.frame_id == frame and head.stamp_ns == stamp_ns
    prefix = 4 + ((12 + len(frame) + 1 + 3) & ~3) + 4
    block = many[len(one):]
    assert len(block) % 8 == 0
    count = n.to_bytes(4, 'little')
    return one[:prefix - 4] + count + one[prefix:] + block * ((n - 1) // 1000)


def test_cdr_peek_reads_header_and_count_of_real_messages():
    msg = fill_path(Path(), [(float(k), 0.0) for k in range(5)], 'a_frame', 12_345_678_901)
    head = header_and_sequence_length(serialize_message(msg))
    assert head == (12_345_678_901, 'a_frame', 5)
    big = huge_path_bytes(3001)
    assert header_and_sequence_length(big).count == 3001
    back = deserialize_message(big, Path)     # laid out as the serializer does
    assert len(back.poses) == 3001 and back.poses[-1].pose.position.y == 1000.0
    for bad in (b'', b'\x00\x01\x00\x00' + b'\x00' * 8, b'\x07\x07' + b'\x00' * 40):
        with pytest.raises(NotCdr):
            header_and_sequence_length(bad)


def test_one_rule_for_the_manager_and_send_waypoints():
    p = PathParams(waypoints_ned=(0.0, 0.0, 10.0, 0.0))
    assert waypoints_verdict(p, [0.0, 0.0, 0.0, 7.0], 10).waypoints_ned == (0.0, 0.0, 0.0, 7.0)
    with pytest.raises(ParameterError, match='shorter than the circle of acceptance R = 6.5'):
        waypoints_verdict(p, [0.0, 0.0, 0.0, 3.0], 10)
    with pytest.raises(ParameterError, match=r'at most 2 waypoints \(max_waypoints\), got 3'):
        waypoints_verdict(p, [0.0, 0.0, 0.0, 10.0, 0.0, 20.0], 2)


def test_100001_poses_on_waypoints_are_refused_from_the_bytes(h):
    """One /waypoints of 100,001 poses: refused before deserializing (11 s for rclpy)."""
    verdicts = h.listen(DiagnosticStatus, '/waypoints_verdict', LATCHED)
    old = h.node.params.value.waypoints_ned
    data = huge_path_bytes(100_001)
    pub = h.publisher(Path, '/waypoints', LATCHED)
    assert h.wait_matched(pub)
    t0 = time.monotonic()
    pub.publish(data)
    assert h.spin_until(lambda: verdicts, DEADLINE)
    took = time.monotonic() - t0
    v = verdicts[-1]
    print('100,001 poses (%.1f MB): refused in %.3f s: %s' % (len(data) / 1e6, took, v.message))
    assert v.level == DiagnosticStatus.ERROR
    assert v.message == 'refused: 100001 poses, more than max_waypoints = 1000'
    assert _values(v) == {K.VERDICT_STAMP: '7000000123', K.VERDICT_WAYPOINTS: '100001'}
    assert h.node.params.value.waypoints_ned == old


def test_an_accepted_waypoints_message_gets_an_ok_verdict(h):
    verdicts = h.listen(DiagnosticStatus, '/waypoints_verdict', LATCHED)
    pub = h.publisher(Path, '/waypoints', LATCHED)
    assert h.wait_matched(pub)
    pub.publish(fill_path(Path(), [(0.0, 0.0), (0.0, 50.0)], 'map', 5_000_000_000))
    assert h.spin_until(lambda: verdicts, DEADLINE)
    assert verdicts[-1].level == DiagnosticStatus.OK
    assert verdicts[-1].message == 'accepted: 2 waypoints, 1 legs; restarting at leg 1'
    assert _values(verdicts[-1])[K.VERDICT_STAMP] == '5000000000'


def _set_remote(h, name, value):
    """Set a parameter through the node's parameter service, as ros2 param set does."""
    client = h.probe.create_client(SetParameters, '/waypoint_manager/set_parameters')
    assert client.wait_for_service(timeout_sec=DEADLINE)
    fut = client.call_async(SetParameters.Request(parameters=[ParameterMsg(name=name,
                                                                           value=value)]))
    assert h.spin_until(fut.done, DEADLINE)
    return fut.result().results[0]


def test_waypoints_ned_is_settable_through_the_parameter_service(h):
    """A double array arrives as array('d'): accepted, and refused only for a real reason."""
    value = ParameterValue(type=ParameterType.PARAMETER_DOUBLE_ARRAY,
                           double_array_value=array.array('d', [0.0, 0.0, 0.0, 40.0]))
    res = _set_remote(h, 'waypoints_ned', value)
    assert res.successful, res.reason
    assert h.node.params.value.waypoints_ned == (0.0, 0.0, 0.0, 40.0)
    value.double_array_value = array.array('d', [0.0, 0.0, 0.0, 3.0])
    res = _set_remote(h, 'waypoints_ned', value)
    assert not res.successful and 'shorter than the circle of acceptance' in res.reason
    assert h.node.params.value.waypoints_ned == (0.0, 0.0, 0.0, 40.0)


@pytest.mark.parametrize('name, value', [('path_max_points', 1_000_000),
                                         ('max_waypoints', 1_000_000), ('max_waypoints', 1)])
def test_bounds_of_the_bounds_are_refused(h, name, value):
    t0 = time.monotonic()
    res = h.node.set_parameters([Parameter(name, value=value)])[0]
    print('%s = %d: refused in %.4f s: %s' % (name, value, time.monotonic() - t0, res.reason))
    assert not res.successful and 'out of range' in res.reason


def test_max_waypoints_applies_to_waypoints_ned_too(h):
    res = h.node.set_parameters([Parameter('max_waypoints', value=7)])[0]
    assert res.successful
    flat = [float(c) for k in range(8) for c in (0.0, 10.0 * k)]
    res = h.node.set_parameters([Parameter('waypoints_ned', value=flat)])[0]
    assert not res.successful and 'at most 7 waypoints (max_waypoints), got 8' in res.reason
