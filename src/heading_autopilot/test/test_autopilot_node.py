"""In-process tests of the autopilot node: pairing, limits, safe output, parameters."""

import math
import re

import pytest
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64

from heading_autopilot.node import AutopilotNode
from ship_ros.ros_conversions import fill_odometry, heading_to_topic
from ship_testing.node_harness import RosHarness


@pytest.fixture
def h():
    harness = RosHarness(AutopilotNode, [Parameter('use_sim_time', value=True)])
    yield harness
    harness.close()


def _io(h):
    odom = h.publisher(Odometry, '/odom')
    heading = h.publisher(Float64, '/heading_ref')
    clock = h.publisher(Clock, '/clock')
    cmds = h.listen(Float64, '/rudder_cmd')
    assert h.wait_matched(odom) and h.wait_matched(heading) and h.wait_matched(clock)
    return odom, heading, clock, cmds


def _clock(clock, seconds):
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = int(seconds), int(round((seconds % 1) * 1e9))
    clock.publish(msg)


def _sent(h):
    """Return the list of every command the node publishes from now on (the node's side)."""
    sent = []
    publish = h.node.pub.publish
    h.node.pub.publish = lambda msg: (sent.append(msg.data), publish(msg))[1]
    return sent


def _took(h, stamp_s):
    """Spin until the node has taken the odometry stamped ``stamp_s`` (a hang's deadline)."""
    assert h.spin_until(lambda: h.node.stamps.last == pytest.approx(stamp_s), 30.0)


def test_one_command_per_state_and_reference_limited_to_35_deg(h):
    odom, heading, clock, cmds = _io(h)
    _clock(clock, 0.0)
    # Heading north, asked to go east: a hard turn to starboard, positive and limited.
    odom.publish(fill_odometry(Odometry(), 0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    heading.publish(Float64(data=heading_to_topic(math.radians(90.0))))
    assert h.spin_until(lambda: len(cmds) == 1)
    sent = _sent(h)
    odom.publish(fill_odometry(Odometry(), 100_000_000, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    _took(h, 0.1)
    assert sent == []                        # a state alone does not make a command
    heading.publish(Float64(data=heading_to_topic(math.radians(90.0))))
    assert h.spin_until(lambda: len(cmds) == 2)
    for c in cmds:
        assert 0.0 <= c.data <= math.radians(35.0) + 1e-12
    assert cmds[1].data > 0.0


def test_nan_heading_holds_rudder_amidships(h):
    odom, heading, clock, cmds = _io(h)
    odom.publish(fill_odometry(Odometry(), 0, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    heading.publish(Float64(data=float('nan')))
    assert h.spin_until(lambda: cmds)
    assert cmds[-1].data == 0.0
    assert h.node.safe_reason == 'non-finite heading reference'


def test_stale_odometry_holds_rudder_amidships_and_resumes(h):
    odom, heading, clock, cmds = _io(h)
    _clock(clock, 10.0)
    odom.publish(fill_odometry(Odometry(), 10_000_000_000, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    heading.publish(Float64(data=heading_to_topic(math.radians(20.0))))
    assert h.spin_until(lambda: cmds)
    _clock(clock, 12.0)                       # 2 s of sim time without odometry (> 1 s)
    assert h.spin_until(lambda: h.node.safe_reason == 'stale odometry')
    assert cmds[-1].data == 0.0
    assert h.node.diag.message == 'safe output: stale odometry'
    # Good inputs again: the controller restarts from the measured heading (first command 0,
    # as on the very first step) and steers on the next one.
    for k, stamp in enumerate((12_000_000_000, 12_100_000_000)):
        n = len(cmds)
        odom.publish(fill_odometry(Odometry(), stamp, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
        heading.publish(Float64(data=heading_to_topic(math.radians(20.0))))
        assert h.spin_until(lambda: len(cmds) > n and h.node.safe_reason == '')
    # (a safe-output tick may have been in flight when the first good pair arrived)
    assert h.spin_until(lambda: cmds[-1].data > 0.0)


def test_nan_odometry_holds_rudder_amidships(h):
    odom, heading, clock, cmds = _io(h)
    odom.publish(fill_odometry(Odometry(), 0, 0.0, 0.0, float('nan'), 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: cmds)
    assert cmds[-1].data == 0.0


@pytest.mark.parametrize('name, value, match', [
    ('k_d', float('nan'), r'^Parameter k_d out of range .* value: nan$'),
    ('nomoto_k', 0.0, r'^nomoto_k: must be > 0'),
    ('delta_max', 2.0, r'^Parameter delta_max out of range Min: 0.0, Max: 0.610865'),
    ('delta_max', math.radians(36.0), r'^Parameter delta_max out of range'),
    ('max_step', 0.0, r'max_step'),
])
def test_bad_parameters_are_refused(h, name, value, match):
    res = h.node.set_parameters([Parameter(name, value=value)])[0]
    assert not res.successful and re.search(match, res.reason), res.reason


def _pair(odom, heading, stamp_ns, psi_ref_deg=20.0):
    odom.publish(fill_odometry(Odometry(), stamp_ns, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    heading.publish(Float64(data=heading_to_topic(math.radians(psi_ref_deg))))


def test_a_stamp_far_ahead_or_backwards_holds_amidships_and_restarts(h):
    odom, heading, clock, cmds = _io(h)
    _pair(odom, heading, 10_000_000_000)
    assert h.spin_until(lambda: len(cmds) == 1)
    _pair(odom, heading, 10_100_000_000)
    assert h.spin_until(lambda: len(cmds) == 2 and cmds[-1].data > 0.0)
    # 20,000 s ahead (the fault was 2e9 s: ~2e9 filter substeps, hours): refused at once.
    _pair(odom, heading, 20_000_000_000_000)
    assert h.spin_until(lambda: 'jumped' in h.node.safe_reason and len(cmds) == 3)
    assert cmds[-1].data == 0.0
    assert 'max_step = 0.5 s' in h.node.diag.message
    assert h.node.state.ref is None                      # the controller was restarted
    # The next stamp starts the restarted controller (whatever the clock did); 0.1 s steps
    # steer again, and a stamp going backwards is refused like a jump.
    for stamp in (10_200_000_000, 10_300_000_000):
        _pair(odom, heading, stamp)
    assert h.spin_until(lambda: h.node.safe_reason == '' and cmds[-1].data > 0.0)
    n = len(cmds)
    _pair(odom, heading, 10_250_000_000)
    assert h.spin_until(lambda: 'backwards by 0.05 s' in h.node.safe_reason and len(cmds) > n)
    assert cmds[-1].data == 0.0


def test_a_gap_between_commands_longer_than_max_step_restarts_the_controller(h):
    odom, heading, clock, cmds = _io(h)
    _pair(odom, heading, 10_000_000_000)
    assert h.spin_until(lambda: len(cmds) == 1)
    # States every 0.1 s but no heading for 0.6 s: the next command would integrate 0.6 s.
    for k in range(1, 7):
        odom.publish(fill_odometry(Odometry(), 10_000_000_000 + k * 100_000_000, 0.0, 0.0,
                                   0.0, 0.4, 0.0, 0.0))
    _took(h, 10.6)
    heading.publish(Float64(data=heading_to_topic(math.radians(20.0))))
    assert h.spin_until(lambda: 'since the last command' in h.node.safe_reason and len(cmds) == 2)
    assert cmds[-1].data == 0.0


def test_a_zero_quaternion_holds_amidships_with_the_reason(h):
    odom, heading, clock, cmds = _io(h)
    reasons = []
    hold = h.node.hold_safe
    h.node.hold_safe = lambda reason, *a: (reasons.append(reason), hold(reason, *a))
    sent = _sent(h)
    # Asked to head north; a zero quaternion used to read as ENU yaw 0 (east), so the second
    # command turned hard to port. It has no heading: amidships, with the reason.
    for stamp in (0, 100_000_000):
        msg = fill_odometry(Odometry(), stamp, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0)
        o = msg.pose.pose.orientation
        o.x = o.y = o.z = o.w = 0.0
        odom.publish(msg)
        heading.publish(Float64(data=heading_to_topic(0.0)))
    # Both states taken, each answered by a hold (a heading alone pairs with nothing).
    assert h.spin_until(lambda: len(reasons) >= 2 and len(cmds) >= 2, 30.0)
    assert sent and all(c == 0.0 for c in sent)
    assert all(c.data == 0.0 for c in cmds)
    assert reasons[0].startswith('odometry refused: zero orientation quaternion')


def test_a_dead_guidance_is_seen_from_the_odometry_stamps_alone(h):
    # No /clock (sparse in lockstep): the odometry stamps carry sim time, so a heading
    # reference that stops while states keep coming goes stale after input_timeout (1 s).
    odom, heading, clock, cmds = _io(h)
    odom.publish(fill_odometry(Odometry(), 50_000_000_000, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    heading.publish(Float64(data=heading_to_topic(math.radians(10.0))))
    assert h.spin_until(lambda: len(cmds) == 1)
    assert h.node.safe_reason == ''
    for k in range(1, 10):                    # 0.9 s of states without a heading: not stale
        odom.publish(fill_odometry(Odometry(), 50_000_000_000 + k * 100_000_000, 0.0, 0.0,
                                   0.0, 0.4, 0.0, 0.0))
        _took(h, 50.0 + k * 0.1)
    h.node.check_inputs()                     # the 0.1 s check, on that time
    assert h.node.safe_reason == ''
    odom.publish(fill_odometry(Odometry(), 51_100_000_000, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: h.node.safe_reason == 'stale heading reference')
    assert cmds[-1].data == 0.0
