"""
bag_recorder node: records every suite topic to a rosbag2-layout MCAP bag.

``ros2 run ship_bags bag_recorder --out DIR [--scenario FILE [--checked-values JSON]]
[--lockstep] [--ros-args ...]``

Subscribes raw (serialized CDR, no deserialization) to every topic of :data:`TOPICS`, reliable,
keep-last 5000 (lockstep loses nothing), transient-local where the publisher is latched; the
sensor topics (/odom, /speed_through_water) turn best effort when their publisher is
(ship_ros.qos_watch). Names are relative: under ``-r __ns:=/NS`` it records ``/NS/odom``
... and stores them under the suite's names (``/odom``), with the namespace in the bag's
metadata and custom_data (``namespace``), so that the bag tools read it as any other bag. A
topic's channel is registered at its first message with the QoS its publishers offer.

Log times are sim time. /clock, /odom and /path_reference carry theirs. Any other message is
logged at the sim time of the latest state the sim had published before it was sent (by the
publishers' source timestamps; :class:`ship_bags.placement.StepPlacer`), so a command is
logged at the step it answers even when the executor hands this node the next /odom first or
the recorder lags; at the stop it takes what is still queued before it closes the bag
(:meth:`BagRecorder.drain`). What a lagging recorder lost, and where it could not place
messages for sure, is logged and stored in the bag (custom_data ``placement`` ``exact`` or
``inexact``, and ``placement_report``, JSON). Chunks are flushed every half second.

SIGINT and SIGTERM never land inside a write: the recorder takes them with a handler that
only notes them (:func:`ship_common.interrupts.install` with ``raising=False``; rclpy's own
handlers are off), and its loop looks between two passes of the executor, each callback
having finished the message in hand. Then it drains what DDS still holds, places the rest,
finishes the file, reads it back and writes metadata the file proves
(:class:`ship_bags.recording.Recording`): ``closed_cleanly: 'true'`` and ``placement:
exact`` only when the file holds every message handed to it; exit status 0.

Readiness is proven from the publishers' side: DDS discovery is asymmetric (this node's
subscription may see a publisher before that publisher has matched it), so the recorder says
``/recorder_ready`` (which a sim started with ``wait_for_recorder`` waits for before its
first state) only once every publisher of every per-step topic reports on ``/step_matched``
(:class:`ship_ros.node_support.MatchedReport`) as many matched subscriptions as the topic
has in the graph, this node's included. The data then prove it: a writer's first sequence
number must be 1, every state must have its answers (``--lockstep``), or the report says
what is lacking. A repeated first state (the sim republishes it while no command came) goes
into the bag once (:class:`ship_bags.placement.FirstState`). ``/recorder_complete``
(latched) says the sim time of the latest state whose answers have all arrived: run_mission
waits for it to reach the last state before it stops the chain. With ``--lockstep`` (every
state is answered once, as in run_mission's lockstep runs) ``placement: exact`` means that
every state has every per-step answer; a state without one (or with two) is named in the
report with the topic, the count and the times.

A write error (a full disk) stops the recorder with the reason and exit code 3, which stops
the mission; the bag stays readable up to its last complete chunk.
"""

import argparse
import json
import os
import subprocess
import sys
import time
from typing import Any, Callable

import rclpy
from rclpy.clock import Clock
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args
from std_msgs.msg import Bool, Float64, String

from ship_bags.bag_format import BagError
from ship_bags.bag_writer import BagWriter, qos_dict
from ship_bags.cdr import message_class
from ship_bags.recording import placement_summary, Recording
from ship_common import __version__, cli, interrupts
from ship_common.cdr_peek import NotCdr
from ship_ros.node_support import LATCHED, make_executor, MATCHED_TOPIC, STEADY
from ship_ros.qos_watch import QosWatch
from ship_common.registry import answer_topics, per_step_topics, recorded_topics
from ship_common.scenario import resolve_scenario, ScenarioError

#: topic -> (type, latched), from ship_common.registry
TOPICS = {t.name: (t.type_name, t.latched) for t in recorded_topics()}
#: the sensor topics (their publishers may be best effort: ship_ros.qos_watch)
SENSOR = {t.name for t in recorded_topics() if t.sensor}
PER_STEP = per_step_topics()
#: Passes over the subscriptions at the stop (each takes what is queued; publishers still
#: running, when the recorder is stopped first by hand, cannot keep it from closing).
DRAIN_PASSES = 5
#: Longest wait of one executor pass [s]: the loop looks for a signal at least this often.
SPIN_PERIOD = 0.05


def git_revision() -> str:
    """Return the source tree's git revision, or '' outside a checkout."""
    here = os.path.dirname(os.path.abspath(__file__))
    try:
        out = subprocess.run(['git', '-C', here, 'rev-parse', '--short', 'HEAD'],
                             capture_output=True, text=True, timeout=5)
        return out.stdout.strip() if out.returncode == 0 else ''
    except (OSError, subprocess.SubprocessError):
        return ''


#: The scenario values that custom_data (metadata.yaml) carries too.
CUSTOM_VALUES = ('title', 'guidance_law', 'seed')


def scenario_record(path: str | None, values: dict[str, str] | None = None
                    ) -> tuple[dict[str, str], dict[str, str]]:
    """
    Return (MCAP metadata record, rosbag2 custom_data) describing the scenario.

    The file's text, and ``values``: those the nodes run with, as text
    (:func:`ship_mission.scenario_values.scenario_values`: the scenario loaded and checked,
    defaults included, or ``scenario_error``, why it did not load). Without them the record
    holds the text only (the analysis loads it again).
    """
    record = {'software': 'vf-path-following %s' % __version__, 'git_revision': git_revision()}
    custom = {'software_version': __version__}
    if path:
        with open(path, encoding='utf-8') as f:
            text = f.read()
        name = os.path.splitext(os.path.basename(path))[0]
        record.update({'scenario_name': name, 'scenario_file': os.path.abspath(path),
                       'scenario_yaml': text})
        custom['scenario_name'] = name
        values = values or {}
        record.update(values)
        custom.update({k: values[k] for k in CUSTOM_VALUES if k in values})
    return record, custom


class BagRecorder(Node):
    """Raw subscriptions to the suite's topics, written through :class:`BagWriter`."""

    def __init__(self, output: str, scenario: str | None, lockstep: bool = False,
                 scenario_values: dict[str, str] | None = None, **node_kw: Any) -> None:
        super().__init__('bag_recorder', **node_kw)
        record, custom = scenario_record(scenario, scenario_values)
        if self.get_namespace() != '/':
            # Topics are stored under the suite's names (/odom), as the bag tools read them;
            # the namespace they were recorded in is stored beside them.
            custom['namespace'] = record['namespace'] = self.get_namespace()
        self.writer = BagWriter(output, custom_data=custom, scenario_record=record)
        self.lockstep = lockstep
        self.rec = Recording(self.writer, {t: ty for t, (ty, _l) in TOPICS.items()}, lockstep,
                             qos_of=self._offered)
        self.placer = self.rec.placer
        self.counts = self.rec.written     #: per topic, the messages whose write returned
        self.complete_through = -1.0
        self.mission_done = False        #: a true /mission_complete was recorded
        self.warned_lag = False
        self._subs: dict[str, Any] = {}
        self.malformed = 0     # messages whose stamp could not be read (not recorded)
        self.qos = QosWatch(self)
        for topic, (type_name, latched) in TOPICS.items():
            if topic in SENSOR:     # reliable, or best effort for a best-effort source
                self._subs[topic] = self.qos.sensor_subscription(
                    message_class(type_name), topic.lstrip('/'),
                    lambda data, info, t=topic: self.on_message(t, data, info), 'auto',
                    depth=5000, raw=True)
                continue
            qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5000,
                             reliability=ReliabilityPolicy.RELIABLE,
                             durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                             else DurabilityPolicy.VOLATILE)
            self._subs[topic] = self.create_subscription(
                message_class(type_name), topic.lstrip('/'),
                lambda data, info, t=topic: self.on_message(t, data, info), qos, raw=True)
        self.create_timer(0.5, self.flush, clock=Clock(clock_type=STEADY))
        # Ready once every per-step publisher has matched every subscription of its topic,
        # as the publishers report (MatchedReport): a sim started with wait_for_recorder waits
        # for this, so the first messages are not missed.
        self.ready = False
        self.ready_logged_at = time.monotonic()
        self.matched: dict[str, dict[str, int]] = {}     #: node -> {topic: matched count}
        self.create_subscription(String, MATCHED_TOPIC, self.on_matched,
                                 QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                                            durability=DurabilityPolicy.TRANSIENT_LOCAL))
        self.pub_ready = self.create_publisher(Bool, 'recorder_ready', LATCHED)
        self.create_timer(0.05, self.check_ready, clock=Clock(clock_type=STEADY))
        self.pub_complete = self.create_publisher(Float64, 'recorder_complete', LATCHED)
        self.pub_complete.publish(Float64(data=-1.0))
        self.create_timer(0.05, self.report_progress, clock=Clock(clock_type=STEADY))
        self.get_logger().info('recording %d topics to %s' % (len(TOPICS), output))

    def on_matched(self, msg: String) -> None:
        """Take a node's matched-subscription counts (/step_matched)."""
        try:
            rep = json.loads(msg.data)
            self.matched[str(rep['node'])] = {str(t): int(n)
                                              for t, n in dict(rep['matched']).items()}
        except (ValueError, KeyError, TypeError):
            self.get_logger().warn('ignored a /step_matched message that is not a report',
                                   throttle_duration_sec=5.0)

    def unmatched(self) -> list[str]:
        """Return the per-step topics not yet matched both ways, with why (empty: ready)."""
        out = []
        for topic in PER_STEP:
            full = self.resolve_topic_name(topic.lstrip('/'))   # /NS/odom in a namespace
            pubs = self.get_publishers_info_by_topic(full)
            if not pubs or self._subs[topic].get_publisher_count() < 1:
                out.append('%s: no publisher matched' % full)
                continue
            subs = self.count_subscribers(full)
            for info in pubs:
                name = '/'.join(p for p in (info.node_namespace.rstrip('/'), info.node_name))
                name = name if name.startswith('/') else '/' + name
                have = self.matched.get(name, {}).get(full)
                if have is None or have < subs:
                    out.append('%s: %s matched %s of %d subscriptions'
                               % (full, name, '?' if have is None else have, subs))
        return out

    def check_ready(self) -> None:
        """Publish /recorder_ready once every per-step publisher matched every reader (timer)."""
        if self.ready:
            return
        missing = self.unmatched()
        now = time.monotonic()
        if missing and now - self.ready_logged_at >= 5.0:
            self.ready_logged_at = now
            self.get_logger().info('not ready: %s' % '; '.join(missing))
        if not missing:
            self.ready = True
            self.pub_ready.publish(Bool(data=True))
            self.get_logger().info('every per-step publisher has matched every subscription: '
                                   'ready')

    def report_progress(self) -> None:
        """Publish /recorder_complete when a later state has all its answers (timer)."""
        if self.rec.state_src is None:
            return
        src, stamp = self.rec.state_src
        if all(self.rec.latest_src.get(t, -1) > src for t in answer_topics()):
            t = stamp * 1e-9
            if t > self.complete_through:
                self.complete_through = t
                self.pub_complete.publish(Float64(data=float(t)))
                if self.mission_done:
                    self.get_logger().info('every per-step answer is in through t = %.1f s '
                                           '(mission complete)' % t)

    def _offered(self, topic: str) -> list:
        out = []
        for info in self.get_publishers_info_by_topic(self.resolve_topic_name(topic.lstrip('/'))):
            q = info.qos_profile
            out.append(qos_dict(
                'reliable' if q.reliability == ReliabilityPolicy.RELIABLE else 'best_effort',
                'transient_local' if q.durability == DurabilityPolicy.TRANSIENT_LOCAL
                else 'volatile'))
        return out

    def on_message(self, topic: str, data: Any, info: dict) -> None:
        """Hand an arrival to the recording (placement, then the bag); stop on a write error."""
        data = bytes(data)
        if topic == '/mission_complete' and len(data) > 4 and data[4]:
            self.mission_done = True        # a std_msgs/Bool true (CDR: header, then the byte)
        # Sequence numbers count per publisher: only the per-step topics have one each.
        seq = int(info.get('publication_sequence_number', 0)) if topic in PER_STEP else 0
        try:
            self.rec.on_message(topic, data, int(info.get('source_timestamp', 0)), seq)
        except NotCdr as exc:      # a malformed message: not recorded, the recorder goes on
            self.malformed += 1
            self.get_logger().warn('not recorded: a %s message whose stamp cannot be read (%s; '
                                   '%d so far)' % (topic, exc, self.malformed),
                                   throttle_duration_sec=5.0)
        except (BagError, OSError) as exc:
            self.fail(exc)
        if not self.warned_lag and self.placer.lost:
            self.warned_lag = True
            self.get_logger().warn('the recorder lags: DDS dropped messages it did not take in '
                                   'time (%s so far); the bag will say so'
                                   % ', '.join('%s %d' % kv for kv in self.placer.lost.items()))

    def flush(self) -> None:
        """Push completed chunks to the disk (timer)."""
        try:
            self.writer.flush()
        except (BagError, OSError) as exc:
            self.fail(exc)

    def fail(self, exc: Exception) -> None:
        """Stop on a write error: the reason, what the bag holds, exit code 3."""
        self.get_logger().error('cannot write the bag: %s; stopping the recording (the bag '
                                'keeps what reached the disk, read up to its last complete '
                                'chunk)' % exc)
        self.writer.close()
        raise SystemExit(3)

    def placement_summary(self) -> str:
        """Return one line on what the placer lost or could not place for sure."""
        rep = self.placer.report()
        rep['recovered_from_clock'] = len(rep.pop('recovered_from_clock_ns'))
        return placement_summary(rep)

    def drain(self) -> int:
        """
        Take what DDS delivered and the executor had not handed over yet; return the count.

        Called at the stop, after the publishers (run_mission stops the recorder last): a
        recorder behind on CPU would otherwise close the bag without the last states it had
        already received. Each topic's messages keep their order; the topics are fed by
        source timestamp, as the placer expects.
        """
        total = 0
        for _pass in range(DRAIN_PASSES):
            taken = []
            for topic, entry in self._subs.items():
                sub = getattr(entry, 'sub', entry)     # a SensorSubscription holds its own
                while True:
                    with sub.handle:
                        got = sub.handle.take_message(sub.msg_type, sub.raw)
                    if got is None:
                        break
                    data, info = got
                    taken.append((int(info.get('source_timestamp', 0)), len(taken), topic,
                                  data, info))
            if not taken:
                return total
            for _src, _k, topic, data, info in sorted(taken, key=lambda m: m[:2]):
                self.on_message(topic, data, info)
            total += len(taken)
        return total

    def destroy_node(self) -> None:
        """Drain, place what is held, close the bag as its file proves, then the node."""
        if not self.writer.closed:
            try:
                drained = self.drain()
                if drained:
                    self.get_logger().info('took %d messages still queued at the stop'
                                           % drained)
                try:
                    self.rec.place_held()
                except (BagError, OSError) as exc:
                    self.fail(exc)
            except SystemExit:
                pass
            summary = self.rec.close()
            if summary:
                self.get_logger().warn('placement inexact: %s' % summary)
            if self.writer.readback_error:
                self.get_logger().error('the bag file does not prove the recording: %s'
                                        % self.writer.readback_error)
        self.get_logger().info('bag closed: %s' % ', '.join(
            '%s %d' % (t, c) for t, c in self.counts.items() if c))
        super().destroy_node()


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser (the ROS arguments are removed before it)."""
    ap = argparse.ArgumentParser(prog='bag_recorder', description='Record the suite to a bag.')
    cli.add_out(ap, 'the bag, a folder to create', required=True, aliases=('--output',))
    cli.add_scenario(ap, what='stored in the bag')
    ap.add_argument('--checked-values', default=None, metavar='JSON',
                    help="the scenario's checked values to store beside it, a JSON object of "
                    'strings (run_mission gives them: ship_mission.scenario_values)')
    ap.add_argument('--lockstep', action='store_true', help='the sim runs in lockstep: every '
                    'state must have every per-step answer for placement: exact')
    return ap


def run_recorder(factory: Callable[[], Node], args: list[str]) -> int:
    """
    Run the recorder until SIGINT, SIGTERM or shutdown; close the bag; return 0.

    The signals are only noted (no exception anywhere, rclpy's handlers off); the loop looks
    between executor passes of at most :data:`SPIN_PERIOD`, so a signal never cuts a message
    or the close short. A write error ends it with SystemExit(3) after the close.
    """
    previous = interrupts.install(raising=False)
    try:
        rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
        try:
            node = factory()
        except BaseException:  # noqa: B902 - the bag folder, or a signal: shut rclpy down
            rclpy.try_shutdown()
            raise
        executor = make_executor()
        executor.add_node(node)
        try:
            while interrupts.signal_seen() is None and rclpy.ok():
                executor.spin_once(timeout_sec=SPIN_PERIOD)
        finally:
            executor.remove_node(node)
            node.destroy_node()
            rclpy.try_shutdown()
        return 0
    finally:
        interrupts.restore(previous)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run ship_bags bag_recorder``."""
    argv = sys.argv if argv is None else argv
    ap = build_parser()
    args = ap.parse_args(remove_ros_args(argv)[1:])
    cli.check_required(ap, args)
    values = None
    if args.checked_values is not None:
        try:
            values = json.loads(args.checked_values)
        except ValueError as exc:
            ap.error('--checked-values: not JSON: %s' % exc)
        if not isinstance(values, dict) or not all(isinstance(v, str) for v in values.values()):
            ap.error('--checked-values: not a JSON object of strings')
    scenario = args.scenario
    if scenario and not os.path.isfile(scenario):
        try:
            scenario = resolve_scenario(scenario)      # a name: its file
        except ScenarioError:
            pass                                       # refused below, as a missing file
    try:
        return run_recorder(lambda: BagRecorder(args.out, scenario, args.lockstep, values),
                            argv)
    except (BagError, OSError) as exc:      # the bag folder cannot be created or written
        print('bag_recorder: cannot record to %s: %s' % (args.out, exc), file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
