"""
Republish a bag's topics on their recorded schedule.

``ros2 run ship_bags play_bag BAG [--rate R] [--topics T ...] [--no-clock]``

Publishes every recorded message (serialized bytes, no re-encoding) at its log time divided by
``--rate``, 0 or in [MIN_RATE, MAX_RATE] (a slower rate would ask for sleeps beyond what the
platform's clock can represent). ``--rate 0`` plays as fast as possible and waits for slow
subscribers (keep-all, reliable). Durability is as recorded (latched topics transient-local),
so any ROS tool or node can consume a recording. A recorded /clock is played like any topic;
a bag without one gets a /clock from the log times, unless ``--no-clock``. DDS stays local
(LOCALHOST discovery) unless the environment says otherwise.
"""

import argparse
import os
import sys
import time

from ship_bags.bag_format import BagError
from ship_bags.bag_reader import read_bag
from ship_bags.cdr import message_class
from ship_common.interrupts import interruptible

#: Slowest and fastest accepted ``--rate`` (sim seconds per wall second) other than 0.
MIN_RATE = 1e-3
MAX_RATE = 1e6


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of play_bag."""
    ap = argparse.ArgumentParser(prog='play_bag', description=__doc__.splitlines()[1])
    ap.add_argument('bag', metavar='BAG', help='the bag to play: a bag folder or an .mcap file')
    ap.add_argument('--rate', type=float, default=1.0, metavar='R',
                    help='playback rate (sim seconds per wall second); 0 = as fast as possible')
    ap.add_argument('--topics', nargs='*', default=None, metavar='TOPIC',
                    help='only these topics')
    ap.add_argument('--no-clock', action='store_true', help='do not synthesise /clock')
    ap.add_argument('--wait-subscribers', type=float, default=1.0, metavar='S',
                    help='wall seconds at most to wait for a subscriber on every topic '
                    'before playing')
    return ap


@interruptible('play_bag')
def main(argv: list[str] | None = None) -> int:
    """Command line of play_bag."""
    args = build_parser().parse_args(argv)
    if not (args.rate == 0.0 or MIN_RATE <= args.rate <= MAX_RATE):
        print('play_bag: --rate must be 0 (as fast as possible) or in [%g, %g], got %r'
              % (MIN_RATE, MAX_RATE, args.rate), file=sys.stderr)
        return 2
    try:
        bag = read_bag(args.bag, set(args.topics) if args.topics else None)
    except BagError as exc:
        print('play_bag: %s' % exc, file=sys.stderr)
        return 2
    if not bag.messages:
        print('play_bag: %s: no messages to play%s' % (
            args.bag, ' on %s' % ' '.join(args.topics) if args.topics else ''), file=sys.stderr)
        return 2
    classes = {}
    for topic, type_name in bag.topics.items():
        if args.topics and topic not in args.topics:
            continue
        try:
            classes[topic] = message_class(type_name)
        except (ImportError, AttributeError, ValueError):
            print('play_bag: %s: type %s of %s is not installed' % (args.bag, type_name, topic),
                  file=sys.stderr)
            return 2
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    import rclpy
    from rclpy.duration import Duration
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rosgraph_msgs.msg import Clock

    from ship_ros.ros_conversions import fill_clock

    rclpy.init()
    node = rclpy.create_node('bag_player')
    pubs = {}
    for topic, cls in classes.items():
        latched = topic in bag.latched
        # Keep-all and reliable: a fast playback waits for slow subscribers instead of
        # overwriting what they have not taken yet.
        qos = QoSProfile(history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                         else DurabilityPolicy.VOLATILE)
        # Relative: ``--ros-args -r __ns:=/NS`` plays the bag into a namespace.
        pubs[topic] = node.create_publisher(cls, topic.lstrip('/'), qos)
    clock_pub = None
    if '/clock' not in pubs and not args.no_clock:
        clock_pub = node.create_publisher(Clock, 'clock', 10)
    msgs = sorted(bag.messages, key=lambda m: m[1])
    if not bag.complete:
        print('play_bag: the bag was not closed cleanly; playing its %d readable messages'
              % len(msgs), file=sys.stderr)
    # Wait until every topic has a subscriber (or the time is up), then a moment more for the
    # subscriber's side of the match: what is published before the match is lost.
    end = time.monotonic() + args.wait_subscribers
    while (time.monotonic() < end
           and not all(p.get_subscription_count() > 0 for p in pubs.values())):
        rclpy.spin_once(node, timeout_sec=0.05)
    settle = min(time.monotonic() + 0.2, end)
    while time.monotonic() < settle:
        rclpy.spin_once(node, timeout_sec=0.05)
    sent = 0
    try:
        t0_wall = time.monotonic()
        t0_log = msgs[0][1] if msgs else 0
        last_clock = None
        for topic, log_ns, data in msgs:
            if args.rate > 0.0:
                due = t0_wall + (log_ns - t0_log) * 1e-9 / args.rate
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
            if clock_pub is not None and log_ns != last_clock:
                clock_pub.publish(fill_clock(Clock(), log_ns))
                last_clock = log_ns
            if topic in pubs:
                pubs[topic].publish(data)
                sent += 1
        # Reliable delivery: do not leave before the subscribers have everything, and say so
        # if they did not take it all.
        unacked = [t for t, pub in pubs.items()
                   if not pub.wait_for_all_acked(Duration(seconds=10.0))]
        if unacked:
            print('play_bag: subscribers did not acknowledge every message within 10 s on %s'
                  % ' '.join(unacked), file=sys.stderr)
            return 1
    except KeyboardInterrupt:
        print('play_bag: interrupted', file=sys.stderr)
        return 130
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    print('play_bag: published %d messages on %d topics' % (sent, len(pubs)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
