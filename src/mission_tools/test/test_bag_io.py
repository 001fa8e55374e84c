"""Bag writer and reader: round trip, fast CDR decoders against rclpy, truncation, errors."""

import os

import pytest
import yaml
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from std_msgs.msg import Float64

from mission_tools.bag_io import (BagError, BagWriter, decode_float64, decode_odometry,
                                  message_definition, qos_dict, read_bag, type_hash)
from ship_common.ros_conversions import fill_odometry


def _odom(k):
    msg = fill_odometry(Odometry(), k * 100_000_000, 1.0 + k, -2.5 * k, 0.3 * k, 0.41, -0.02,
                        0.01 * k, frame_id='map', child_frame_id='base_link_%d' % (k % 3))
    return msg


def _write(folder, n=500):
    w = BagWriter(str(folder), {'scenario_name': 'test'}, {'scenario_yaml': 'a: 1'},
                  chunk_size=4096)
    w.add_topic('/odom', 'nav_msgs/msg/Odometry', [qos_dict('reliable', 'volatile', 10)])
    w.add_topic('/x', 'std_msgs/msg/Float64', [qos_dict('reliable', 'volatile', 10)])
    sent = []
    for k in range(n):
        a = serialize_message(_odom(k))
        b = serialize_message(Float64(data=k * 0.5))
        w.write('/odom', k * 100_000_000, a)
        w.write('/x', k * 100_000_000, b)
        sent += [('/odom', k * 100_000_000, a), ('/x', k * 100_000_000, b)]
    w.close()
    return sent


def test_round_trip_and_metadata(tmp_path):
    sent = _write(tmp_path / 'b')
    bag = read_bag(str(tmp_path / 'b'))
    assert bag.complete and bag.profile == 'ros2'
    assert bag.messages == sent
    assert bag.scenario == {'scenario_yaml': 'a: 1'}
    assert bag.topics == {'/odom': 'nav_msgs/msg/Odometry', '/x': 'std_msgs/msg/Float64'}
    assert bag.channel_meta['/x']['topic_type_hash'] == type_hash('std_msgs/msg/Float64')
    assert yaml.safe_load(bag.channel_meta['/x']['offered_qos_profiles'])[0]['depth'] == 10
    assert bag.schemas['std_msgs/msg/Float64'] == ('ros2msg',
                                                   message_definition('std_msgs/msg/Float64'))
    info = yaml.safe_load(open(tmp_path / 'b' / 'metadata.yaml'))['rosbag2_bagfile_information']
    assert info['message_count'] == 1000
    assert info['duration']['nanoseconds'] == 499 * 100_000_000
    assert info['custom_data'] == {'scenario_name': 'test', 'closed_cleanly': 'true'}


def test_writer_refuses_an_existing_folder(tmp_path):
    (tmp_path / 'b').mkdir()
    with pytest.raises(BagError, match='exists already'):
        BagWriter(str(tmp_path / 'b'))


def test_fast_decoders_equal_rclpy():
    for k in range(20):
        msg = _odom(k)
        sec, nsec, px, py, qx, qy, qz, qw, vx, vy, wz = decode_odometry(serialize_message(msg))
        p, q, tw = msg.pose.pose.position, msg.pose.pose.orientation, msg.twist.twist
        assert (sec, nsec) == (msg.header.stamp.sec, msg.header.stamp.nanosec)
        assert (px, py, qx, qy, qz, qw) == (p.x, p.y, q.x, q.y, q.z, q.w)
        assert (vx, vy, wz) == (tw.linear.x, tw.linear.y, tw.angular.z)
    assert decode_float64(serialize_message(Float64(data=-3.25))) == -3.25


@pytest.mark.parametrize('fraction', [0.05, 0.3, 0.5, 0.77, 0.99])
def test_a_cut_bag_reads_up_to_its_last_complete_chunk(tmp_path, fraction):
    sent = _write(tmp_path / 'b')
    path = tmp_path / 'b' / 'b_0.mcap'
    data = path.read_bytes()
    path.write_bytes(data[:int(len(data) * fraction)])
    bag = read_bag(str(tmp_path / 'b'))
    assert not bag.complete and bag.problem
    assert bag.messages == sent[:len(bag.messages)]
    if fraction > 0.3:
        assert len(bag.messages) > 0.5 * fraction * len(sent)


def test_not_mcap_and_missing(tmp_path):
    with pytest.raises(BagError, match='no such bag'):
        read_bag(str(tmp_path / 'nope'))
    junk = tmp_path / 'j.mcap'
    junk.write_bytes(b'hello')
    with pytest.raises(BagError, match='not an MCAP file'):
        read_bag(str(junk))
    os.mkdir(tmp_path / 'd')
    (tmp_path / 'd' / 'metadata.yaml').write_text(
        'rosbag2_bagfile_information: {storage_identifier: sqlite3}\n')
    with pytest.raises(BagError, match="storage 'sqlite3' is not mcap"):
        read_bag(str(tmp_path / 'd'))
