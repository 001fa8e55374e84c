"""The bag recorder node in-process: a full disk stops it with the reason, the bag readable."""

import pytest
import yaml
from nav_msgs.msg import Odometry
from rclpy.duration import Duration
from rclpy.qos import QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from ship_bags.bag_reader import read_bag
from ship_bags.bag_recorder import BagRecorder
from ship_ros.ros_conversions import fill_odometry
from ship_common.timeutil import split_ns
from ship_testing.node_harness import RosHarness


def test_a_full_disk_stops_the_recorder_with_the_reason(tmp_path, full_disk):
    full_disk(40_000)
    out = str(tmp_path / 'bag')
    with pytest.raises(SystemExit) as stop:
        with RosHarness(lambda context, parameter_overrides: BagRecorder(
                out, None, context=context)) as h:
            qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
            odom = h.publisher(Odometry, '/odom', qos)
            clock = h.publisher(Clock, '/clock', qos)
            assert h.wait_matched(odom) and h.wait_matched(clock)
            for k in range(3000):
                ns = k * 100_000_000
                c = Clock()
                c.clock.sec, c.clock.nanosec = split_ns(ns)
                clock.publish(c)
                odom.publish(fill_odometry(Odometry(), ns, 1.0 * k, 0.5, 0.1, 4.0, 0.0, 0.0))
                if k % 50 == 0:
                    h.spin_for(0.01)
            h.spin_for(5.0)
    assert stop.value.code == 3
    bag = read_bag(out)
    assert not bag.complete and bag.count('/odom') > 50
    with open(tmp_path / 'bag' / 'metadata.yaml') as f:
        custom = yaml.safe_load(f)['rosbag2_bagfile_information']['custom_data']
    assert custom['closed_cleanly'] == 'false' and 'No space left' in custom['write_error']


def test_messages_queued_but_not_taken_at_the_stop_are_in_the_bag(tmp_path):
    """A recorder behind on CPU: what DDS delivered and the executor did not hand over yet."""
    out = str(tmp_path / 'bag')
    with RosHarness(lambda context, parameter_overrides: BagRecorder(
            out, None, context=context)) as h:
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE)
        odom = h.publisher(Odometry, '/odom', qos)
        assert h.wait_matched(odom)
        for k in range(200):
            odom.publish(fill_odometry(Odometry(), k * 100_000_000, 1.0 * k, 0.5, 0.1, 4.0,
                                       0.0, 0.0))
        # Delivered: the recorder's reader acknowledged every message (nothing spun since).
        assert odom.wait_for_all_acked(Duration(seconds=600))
        assert h.node.counts['/odom'] == 0
        # The harness's close stops the recorder as SIGINT does (destroy_node).
    bag = read_bag(out)
    assert bag.count('/odom') == 200
    assert [t for topic, t, _d in bag.messages if topic == '/odom'] == [
        k * 100_000_000 for k in range(200)]
