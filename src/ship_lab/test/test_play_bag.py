"""
play_bag --rate: a bag's schedule played at twice its speed, measured at a subscriber.

Measured by the publisher's source timestamps (when play_bag sent each message), not by when
they arrived: delivery jitter on a loaded machine cannot make the schedule look early. A
player is never early (it sleeps until each message is due); how late a loaded machine makes
it is not asserted (no wall-clock margin): the schedule of rate 2 is twice as dense as that
of rate 1, and the test checks that none is sent ahead of it.
"""

import os
import subprocess
import sys

import pytest
from nav_msgs.msg import Odometry
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import serialize_message

from ship_bags.bag_reader import read_bag
from ship_bags.bag_writer import BagWriter, qos_dict
from ship_common.timeutil import seconds_to_ns
from ship_lab.series_to_bag import series_messages, TOPIC_TYPES
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config
from ship_testing.node_harness import RosHarness

SPAN = 6.0    # [s] sim time of the bag: 61 states, 0.1 s apart


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    """A 6 s in-process run of short_two_legs, written with the suite's writer as bench does."""
    cfg = load_config('short_two_legs')
    ts = run_batch(cfg, time_limit=SPAN)
    folder = str(tmp_path_factory.mktemp('play') / 'six_seconds')
    w = BagWriter(folder, {}, {'scenario_name': 'short_two_legs'})
    for topic, ty in TOPIC_TYPES.items():
        latched = topic in ('/path', '/mission_complete')
        w.add_topic(topic, ty, [qos_dict('reliable', 'transient_local' if latched
                                         else 'volatile')])
    for i, topic, msg in series_messages(ts, cfg):
        w.write(topic, seconds_to_ns(float(ts['t'][max(i, 0)])), serialize_message(msg))
    w.close()
    return folder


def _play(folder, rate):
    """Play /odom of ``folder`` at ``rate``; return [(source time sent [s], stamp [s])]."""
    got = []
    with RosHarness() as h:
        qos = QoSProfile(depth=1000, history=HistoryPolicy.KEEP_ALL,
                         reliability=ReliabilityPolicy.RELIABLE)
        h.probe.create_subscription(
            Odometry, '/odom', lambda m, info: got.append(
                (info['source_timestamp'] * 1e-9,
                 m.header.stamp.sec + m.header.stamp.nanosec * 1e-9)), qos)
        env = dict(os.environ, ROS_DOMAIN_ID=str(h.context.get_domain_id()))
        proc = subprocess.Popen([sys.executable, '-m', 'ship_bags.play_bag', folder,
                                 '--rate', str(rate), '--topics', '/odom', '--no-clock',
                                 '--wait-subscribers', '5'],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True)
        try:
            expected = read_bag(folder).count('/odom')
            h.spin_until(lambda: len(got) >= expected or proc.poll() is not None, 60.0)
            h.spin_until(lambda: len(got) >= expected, 2.0)
            out, err = proc.communicate(timeout=30)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert proc.returncode == 0, err
    assert 'published %d messages on 1 topics' % expected in out
    assert len(got) == expected, (len(got), expected)
    return got


def test_rate_2_plays_the_bag_in_half_its_span(bag):
    log = [t for topic, t, _ in read_bag(bag).messages if topic == '/odom']
    assert (max(log) - min(log)) * 1e-9 == pytest.approx(SPAN)
    got = _play(bag, 2.0)
    stamps = [s for _, s in got]
    assert stamps == pytest.approx([0.1 * k for k in range(61)])    # all, in order
    sent = [w - got[0][0] for w, _ in got]
    # 6 s of log time at rate 2: each state sent at half its sim time after the first, never
    # before (1 ms for the clocks' resolution), so the whole at 3 s or later.
    assert all(w >= s / 2 - 1e-3 for w, s in zip(sent, stamps)), sent
    assert sent[-1] >= SPAN / 2 - 1e-3
