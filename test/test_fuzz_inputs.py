"""
Malformed CDR on every subscription of every suite node: the node goes on and still answers.

One node per suite node (in-process: an exception in a callback ends the spin and the test),
all cases through it: for each subscription the node has, a probe publishes the message's
valid CDR truncated, padded, and random bytes (fixed seeds), then a valid sentinel. Messages
that rmw cannot deserialize never reach a typed subscription (Fast DDS drops them); the
count of deliveries the test expects is computed with the same deserializer, and the node's
callback is wrapped to count them, so readiness is proven by data. Afterwards the node
answers a valid input. The waypoint manager's raw /waypoints refuses what does not
deserialize with a verdict.
"""

import random

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry, Path as PathMsg
from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.parameter import Parameter
from rclpy.serialization import deserialize_message, serialize_message
from std_msgs.msg import Bool, Float64

from heading_autopilot.node import AutopilotNode
from ship_ros.node_support import LATCHED
from ship_ros.ros_conversions import fill_odometry, fill_path, fill_path_reference
from ship_sim.node import ShipSimNode
from ship_testing.node_harness import RosHarness
from vf_guidance.node import GuidanceNode
from waypoint_manager.node import WaypointManagerNode


RCLError = _rclpy.RCLError


def cases(msg_type, seed):
    """Valid CDR truncated and padded, and random bytes, of ``msg_type`` (fixed seed)."""
    rng = random.Random(seed)
    good = serialize_message(msg_type())
    out = [good[:len(good) // 2], good[:5], good[:-1], good + bytes(40),
           b'\x00\x01\x00\x00' + bytes(rng.getrandbits(8) for _ in range(64)),
           bytes(rng.getrandbits(8) for _ in range(64)),
           b'\x00\x01\x00\x00' + b'\xff' * 32]
    if len(good) > 44:
        out.append(good[:-40])
    return out


def delivered(msg_type, data):
    """Return True when rmw deserializes ``data`` as ``msg_type`` (then the callback gets it)."""
    try:
        deserialize_message(data, msg_type)
    except Exception:  # noqa: B902 - rclpy's RMWError
        return False
    return True


def fuzz_every_subscription(h, seed):
    """Fuzz each subscription of the node under test; return {topic: refusals seen}."""
    for k, sub in enumerate(list(h.node.subscriptions)):
        got = []
        inner = sub.callback
        sub.callback = lambda *a, inner=inner, got=got: (got.append(a[0]), inner(*a))[1]
        pub = h.probe.create_publisher(sub.msg_type, sub.topic_name, sub.qos_profile)
        assert h.wait_matched(pub)
        sent = []
        for data in cases(sub.msg_type, seed + k):
            try:
                pub.publish(data)
            except RCLError:      # Fast DDS refuses to send some (it deserializes them)
                continue
            sent.append(data)
        assert sent, sub.topic_name
        sentinel = serialize_message(sub.msg_type())
        pub.publish(sentinel)                              # valid, and sent last
        if sub.qos_profile.depth > len(sent):
            # Every message rmw can deserialize is delivered, the sentinel last.
            expected = sum(delivered(sub.msg_type, d) for d in sent) + 1
            assert h.spin_until(lambda: len(got) >= expected), (sub.topic_name, len(got))
        else:     # a latched depth-1 topic keeps only the newest: the sentinel arrives
            last = sentinel if sub.raw else deserialize_message(sentinel, sub.msg_type)
            assert h.spin_until(lambda: got and got[-1] == last), sub.topic_name
        sub.callback = inner
        h.probe.destroy_publisher(pub)


def _odom(stamp_ns):
    return fill_odometry(Odometry(), stamp_ns, 0.0, 0.0, 0.0, 5.0, 0.0, 0.0)


def _next_stamp_ns(node):
    """A stamp 0.1 s after the last one the node's stamp guard accepted."""
    return int(round((node.stamps.last or 0.0) * 1e9)) + 100_000_000


SIM_TIME = [Parameter('use_sim_time', value=True)]   # /clock fuzzed too; the sentinel sets 0


def test_waypoint_manager_survives_and_refuses_a_truncated_path_with_a_verdict():
    with RosHarness(WaypointManagerNode) as h:
        verdicts = h.listen(DiagnosticStatus, '/waypoints_verdict', LATCHED)
        fuzz_every_subscription(h, 1)
        # The fault: a valid 3-pose /waypoints cut by 40 bytes (the header peek passes it).
        path = fill_path(PathMsg(), [(0.0, 0.0), (0.0, 300.0), (200.0, 500.0)], 'map', 0)
        path.header.stamp.sec = 77
        data = serialize_message(path)
        pub = h.probe.create_publisher(PathMsg, '/waypoints', 10)
        assert h.wait_matched(pub)
        pub.publish(data[:-40])
        assert h.spin_until(lambda: any(v.values[0].value == str(77 * 10**9) for v in verdicts))
        v = [v for v in verdicts if v.values[0].value == str(77 * 10**9)][-1]
        assert v.level == DiagnosticStatus.ERROR
        assert v.message.startswith('refused: not a nav_msgs/Path'), v.message
        assert 'not a nav_msgs/Path' in h.node.diag.values['waypoints_refused']
        pub.publish(data)                                 # the whole message: accepted
        assert h.spin_until(lambda: verdicts[-1].message.startswith('accepted: 3 waypoints'))
        refs = h.listen(PoseStamped, '/path_reference')
        odom = h.probe.create_publisher(Odometry, '/odom', 10)
        assert h.wait_matched(odom)
        odom.publish(_odom(10**9))
        assert h.spin_until(lambda: refs)


def test_guidance_survives_and_answers():
    with RosHarness(GuidanceNode, SIM_TIME) as h:
        fuzz_every_subscription(h, 2)
        heading = h.listen(Float64, '/heading_ref')
        odom = h.probe.create_publisher(Odometry, '/odom', 10)
        ref = h.probe.create_publisher(PoseStamped, '/path_reference', 10)
        assert h.wait_matched(odom) and h.wait_matched(ref)
        stamp = _next_stamp_ns(h.node)
        odom.publish(_odom(stamp))
        ref.publish(fill_path_reference(PoseStamped(), stamp, 0.0, 0.0, 0.0))
        assert h.spin_until(lambda: heading)


def test_autopilot_survives_and_answers():
    with RosHarness(AutopilotNode, SIM_TIME) as h:
        fuzz_every_subscription(h, 3)
        h.node.on_paused(Bool(data=False))    # a fuzzed /guidance_paused may have said true
        cmds = h.listen(Float64, '/rudder_cmd')
        odom = h.probe.create_publisher(Odometry, '/odom', 10)
        heading = h.probe.create_publisher(Float64, '/heading_ref', 10)
        assert h.wait_matched(odom) and h.wait_matched(heading)
        n = len(cmds)
        odom.publish(_odom(_next_stamp_ns(h.node)))
        heading.publish(Float64(data=0.3))
        assert h.spin_until(lambda: len(cmds) > n and h.node.safe_reason == '')


@pytest.mark.parametrize('seed', [4])
def test_sim_survives_and_steps_on_a_valid_command(seed):
    with RosHarness(ShipSimNode, [Parameter('lockstep_min_subscribers', value=1),
                                  Parameter('start_delay', value=0.0),
                                  Parameter('halt_on_mission_complete', value=False)]) as h:
        states = h.listen(Odometry, '/odom')
        cmd = h.probe.create_publisher(Float64, '/rudder_cmd', 10)
        assert h.spin_until(lambda: states)               # started: the first state
        fuzz_every_subscription(h, seed)
        n = len(states)
        cmd.publish(Float64(data=0.0))
        assert h.spin_until(lambda: len(states) > n)      # a valid command steps it
