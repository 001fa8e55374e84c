"""
bag_recorder node: records every suite topic to a rosbag2-layout MCAP bag.

``ros2 run mission_tools bag_recorder --output DIR [--scenario FILE] [--ros-args ...]``

Subscribes raw (serialized CDR, no deserialization) to every topic of :data:`TOPICS`, reliable,
keep-last 5000 (lockstep loses nothing), transient-local where the publisher is latched. A
topic's channel is registered at its first message with the QoS its publishers offer.

Log times are sim time. /clock and /odom carry theirs. Any other message is logged at the sim
time of the latest state the sim had published before it was sent (by the publishers' source
timestamps), so a command is logged at the step it answers even when the executor hands this
node the next /odom first. Such messages wait until a later /odom has arrived (messages of one
topic arrive in order; across topics they need not). Chunks are
flushed every half second; SIGINT closes the bag.
"""

import argparse
import bisect
import os
import subprocess
import sys
from typing import Any

import yaml
from rclpy.clock import Clock
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.utilities import remove_ros_args
from std_msgs.msg import Bool

from mission_tools.bag_io import BagWriter, decode_stamp_ns, message_class, qos_dict
from ship_common import __version__
from ship_common.node_support import LATCHED, run_node, STEADY
from vf_guidance.guidance import GuidanceParams

#: topic -> (type, latched)
TOPICS = {
    '/clock': ('rosgraph_msgs/msg/Clock', False),
    '/odom': ('nav_msgs/msg/Odometry', False),
    '/rudder_cmd': ('std_msgs/msg/Float64', False),
    '/rudder_angle': ('std_msgs/msg/Float64', False),
    '/shaft_speed': ('std_msgs/msg/Float64', False),
    '/heading_ref': ('std_msgs/msg/Float64', False),
    '/cross_track_error': ('std_msgs/msg/Float64', False),
    '/path': ('nav_msgs/msg/Path', True),
    '/path_reference': ('geometry_msgs/msg/PoseStamped', False),
    '/mission_complete': ('std_msgs/msg/Bool', True),
    '/diagnostics': ('diagnostic_msgs/msg/DiagnosticArray', False),
}
PER_STEP = ('/clock', '/odom', '/rudder_cmd', '/rudder_angle', '/shaft_speed', '/heading_ref',
            '/cross_track_error', '/path_reference')


def git_revision() -> str:
    """Return the source tree's git revision, or '' outside a checkout."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        out = subprocess.run(['git', '-C', here, 'rev-parse', '--short', 'HEAD'],
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() if out.returncode == 0 else ''
    except (OSError, subprocess.SubprocessError):
        return ''


def scenario_record(path: str | None) -> tuple[dict[str, str], dict[str, str]]:
    """Return (MCAP metadata record, rosbag2 custom_data) describing the scenario."""
    record = {'software': 'vf-path-following %s' % __version__, 'git_revision': git_revision()}
    custom = {'software_version': __version__}
    if path:
        with open(path, encoding='utf-8') as f:
            text = f.read()
        doc = yaml.safe_load(text) or {}
        name = os.path.splitext(os.path.basename(path))[0]
        ship = (doc.get('ship_sim') or {}).get('ros__parameters', {})
        wpm = (doc.get('waypoint_manager') or {}).get('ros__parameters', {})
        title = (doc.get('mission') or {}).get('ros__parameters', {}).get('title', '')
        law = (doc.get('vf_guidance') or {}).get('ros__parameters', {}).get(
            'guidance_law', GuidanceParams.guidance_law)
        record.update({'scenario_name': name, 'scenario_file': os.path.abspath(path),
                       'scenario_yaml': text, 'title': str(title),
                       'model_variant': str(ship.get('model_variant', 'literal')),
                       'current_speed': repr(ship.get('current_speed', 0.0)),
                       'current_direction_deg': repr(ship.get('current_direction_deg', 0.0)),
                       'path_type': str(wpm.get('path_type', 'straight')),
                       'waypoints_ned': repr(wpm.get('waypoints_ned', [])),
                       'guidance_law': str(law)})
        custom.update({'scenario_name': name, 'title': str(title), 'guidance_law': str(law)})
    return record, custom


class BagRecorder(Node):
    """Raw subscriptions to the suite's topics, written through :class:`BagWriter`."""

    def __init__(self, output: str, scenario: str | None) -> None:
        super().__init__('bag_recorder')
        record, custom = scenario_record(scenario)
        self.writer = BagWriter(output, custom_data=custom, scenario_record=record)
        self.timeline_src: list[int] = []    # source timestamps of states [ns, wall]
        self.timeline_stamp: list[int] = []  # their sim stamps [ns]
        self.pending: list[tuple[int, str, bytes]] = []
        self.counts = {t: 0 for t in TOPICS}
        self._subs: dict[str, Any] = {}
        for topic, (type_name, latched) in TOPICS.items():
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                             else DurabilityPolicy.VOLATILE)
            self._subs[topic] = self.create_subscription(
                message_class(type_name), topic,
                lambda data, info, t=topic: self.on_message(t, data, info), qos, raw=True)
        self.create_timer(0.5, self.writer.flush, clock=Clock(clock_type=STEADY))
        # Ready once every per-step subscription has matched its publisher: a sim started with
        # wait_for_recorder waits for this, so the first messages are not missed.
        self.ready = False
        self.pub_ready = self.create_publisher(Bool, '/recorder_ready', LATCHED)
        self.create_timer(0.05, self.check_ready, clock=Clock(clock_type=STEADY))
        self.get_logger().info('recording %d topics to %s' % (len(TOPICS), output))

    def check_ready(self) -> None:
        """Publish /recorder_ready once all per-step topics have a matched publisher."""
        if self.ready:
            return
        if all(self._subs[t].get_publisher_count() >= 1 for t in PER_STEP):
            self.ready = True
            self.pub_ready.publish(Bool(data=True))
            self.get_logger().info('all per-step topics matched: ready')

    def _offered(self, topic: str) -> list:
        out = []
        for info in self.get_publishers_info_by_topic(topic):
            q = info.qos_profile
            out.append(qos_dict(
                'reliable' if q.reliability == ReliabilityPolicy.RELIABLE else 'best_effort',
                'transient_local' if q.durability == DurabilityPolicy.TRANSIENT_LOCAL
                else 'volatile'))
        return out

    def on_message(self, topic: str, data: Any, info: dict) -> None:
        """Log a state at its stamp; hold anything else until a later state has been seen."""
        src = int(info.get('source_timestamp', 0))
        data = bytes(data)
        if topic == '/clock':
            self._write(topic, decode_stamp_ns(data), data)
        elif topic == '/odom':
            # One topic arrives in order, so when odom k+1 is here, odom k is too: a message
            # sent before odom k+1 can be placed now.
            stamp = decode_stamp_ns(data)
            k = bisect.bisect_right(self.timeline_src, src)
            self.timeline_src.insert(k, src)
            self.timeline_stamp.insert(k, stamp)
            self._write(topic, stamp, data)
            self._release(src)
        else:
            self.pending.append((src, topic, data))

    def _release(self, before_src: int | None) -> None:
        keep = []
        for src, topic, data in self.pending:
            if before_src is None or src < before_src:
                k = bisect.bisect_right(self.timeline_src, src) - 1
                self._write(topic, self.timeline_stamp[k] if k >= 0 else 0, data)
            else:
                keep.append((src, topic, data))
        self.pending = keep

    def _write(self, topic: str, log_time: int, data: bytes) -> None:
        if topic not in self.writer.topics:
            self.writer.add_topic(topic, TOPICS[topic][0], self._offered(topic))
        self.writer.write(topic, log_time, data)
        self.counts[topic] += 1

    def destroy_node(self) -> None:
        """Write what is still held, close the bag, then the node."""
        self._release(None)
        self.writer.close()
        self.get_logger().info('bag closed: %s' % ', '.join(
            '%s %d' % (t, c) for t, c in self.counts.items() if c))
        super().destroy_node()


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run mission_tools bag_recorder``."""
    argv = sys.argv if argv is None else argv
    ap = argparse.ArgumentParser(prog='bag_recorder', description='Record the suite to a bag.')
    ap.add_argument('--output', required=True, help='bag folder to create')
    ap.add_argument('--scenario', default=None, help='scenario file to store in the bag')
    args = ap.parse_args(remove_ros_args(argv)[1:])
    return run_node(lambda: BagRecorder(args.output, args.scenario), argv)


if __name__ == '__main__':
    sys.exit(main())
