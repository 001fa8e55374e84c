"""In-process tests of the sim node: lockstep stepping, frames, bad commands, parameters."""

import math

import time

import pytest
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, Float64

from ship_common.frames import yaw_from_quaternion
from ship_ros.node_support import LATCHED
from ship_sim.node import ShipSimNode
from ship_testing.node_harness import RosHarness


@pytest.fixture
def h():
    harness = RosHarness(ShipSimNode, [Parameter('lockstep_min_subscribers', value=1),
                                       Parameter('start_delay', value=0.0)])
    yield harness
    harness.close()


def test_lockstep_publishes_the_initial_state_then_steps_per_command(h):
    odoms = h.listen(Odometry, '/odom')
    clocks = h.listen(Clock, '/clock')
    cmd = h.publisher(Float64, '/rudder_cmd')
    assert h.spin_until(lambda: odoms)
    o = odoms[0]
    assert (o.header.stamp.sec, o.header.stamp.nanosec) == (0, 0)
    assert (o.header.frame_id, o.child_frame_id) == ('map', 'base_link')
    q = o.pose.pose.orientation
    # psi0 = 26 deg (NED) is ENU yaw 64 deg; surge 0.41 m/s plus the (zero) current.
    assert yaw_from_quaternion(q.x, q.y, q.z, q.w) == pytest.approx(math.radians(64.0))
    assert o.twist.twist.linear.x == pytest.approx(0.41)
    assert h.node.k == 0                        # lockstep: waits for the command
    assert h.wait_matched(cmd)
    cmd.publish(Float64(data=math.radians(10.0)))
    # (The watchdog may have republished the initial state meanwhile: stamp 0 again.)

    def stamps():
        return [(o.header.stamp.sec, o.header.stamp.nanosec) for o in odoms]
    assert h.spin_until(lambda: (0, 100_000_000) in stamps(), 30.0)
    first_step = stamps().index((0, 100_000_000))
    assert set(stamps()[:first_step]) == {(0, 0)}
    # /clock with the first state, then every clock_publish_period (1 s) of sim time only:
    # the node's own record of its last /clock, and what arrived of it.
    assert h.node.k >= 1 and h.node.clock_sent_ns == 0
    assert set((c.clock.sec, c.clock.nanosec) for c in clocks) <= {(0, 0)}


@pytest.mark.parametrize('period, expected_ms', [(0.3, [0, 300, 600]),
                                                 (0.0, [0, 100, 200, 300, 400, 500, 600, 700])])
def test_clock_is_published_every_clock_publish_period_and_at_a_halt(period, expected_ms):
    harness = RosHarness(ShipSimNode, [Parameter('lockstep_min_subscribers', value=1),
                                       Parameter('start_delay', value=0.0),
                                       Parameter('clock_publish_period', value=period)])
    try:
        odoms = harness.listen(Odometry, '/odom')
        clocks = harness.listen(Clock, '/clock')
        cmd = harness.publisher(Float64, '/rudder_cmd')
        done = harness.publisher(Bool, '/mission_complete', LATCHED)
        assert harness.spin_until(lambda: odoms) and harness.wait_matched(cmd)
        for k in range(1, 8):                   # states 1..7 (0.1 .. 0.7 s)
            cmd.publish(Float64(data=0.0))
            assert harness.spin_until(lambda: len(odoms) == k + 1)

        def ms():
            return [c.clock.sec * 1000 + c.clock.nanosec // 1_000_000 for c in clocks]
        # The node sent its last /clock at 0.6 s (its own record); wait until it is here.
        assert harness.node.clock_sent_ns == expected_ms[-1] * 1_000_000
        assert harness.spin_until(lambda: len(ms()) >= len(expected_ms), 30.0)
        assert ms() == expected_ms
        # A halt publishes the /clock of the state it stops at (0.7 s), once.
        assert harness.wait_matched(done)
        done.publish(Bool(data=True))
        assert harness.spin_until(lambda: harness.node.halted)
        want = sorted(set(expected_ms) | {700})
        assert harness.node.clock_sent_ns == 700_000_000
        assert harness.spin_until(lambda: len(ms()) >= len(want), 30.0)
        assert ms() == want
    finally:
        harness.close()


def test_positive_rudder_turns_to_starboard(h):
    odoms = h.listen(Odometry, '/odom')
    angles = h.listen(Float64, '/rudder_angle')
    cmd = h.publisher(Float64, '/rudder_cmd')
    assert h.spin_until(lambda: odoms) and h.wait_matched(cmd)
    for k in range(100):
        cmd.publish(Float64(data=math.radians(35.0)))
        assert h.spin_until(lambda: len(odoms) == k + 2)
    # Turning to starboard is clockwise: FLU angular z negative; the rudder angle positive.
    assert odoms[-1].twist.twist.angular.z < 0.0
    assert angles[-1].data > 0.0


def test_nan_command_is_taken_as_amidships(h):
    odoms = h.listen(Odometry, '/odom')
    cmd = h.publisher(Float64, '/rudder_cmd')
    assert h.spin_until(lambda: odoms) and h.wait_matched(cmd)
    cmd.publish(Float64(data=float('nan')))
    assert h.spin_until(lambda: len(odoms) == 2)
    assert h.node.bad_commands == 1 and h.node.cmd == 0.0
    assert all(math.isfinite(v) for v in (odoms[1].pose.pose.position.x,
                                          odoms[1].twist.twist.angular.z))


@pytest.mark.parametrize('name, value, match', [
    ('model_variant', 'other', 'model_variant: must be one of literal, consistent, mmg'),
    ('current_speed', float('inf'), 'Parameter current_speed out of range'),
    ('mode', 'fast', 'mode'),
])
def test_bad_parameters_are_refused(h, name, value, match):
    res = h.node.set_parameters([Parameter(name, value=value)])[0]
    assert not res.successful and match in res.reason


def test_realtime_mode_steps_on_the_wall_clock_without_commands():
    # 10 Hz control at 10x real time: about 100 states per wall second, stamps 0.1 s apart.
    t_start = time.monotonic()      # the sim's time 0 is no earlier than this
    with RosHarness(ShipSimNode, [Parameter('mode', value='realtime'),
                                  Parameter('real_time_factor', value=10.0),
                                  Parameter('start_delay', value=0.0)]) as h:
        got = []     # (stamp [s], arrival on the monotonic clock [s])
        h.probe.create_subscription(Odometry, '/odom', lambda m: got.append(
            (m.header.stamp.sec + m.header.stamp.nanosec * 1e-9, time.monotonic())), 1000)
        # Evidence, not a count in a fixed wall time: 50 states arrive with no command sent,
        # 0.1 s apart, and none arrived before the wall clock times the factor allowed it (a
        # loaded machine can only make the sim late). The deadline is one only a hang reaches.
        assert h.spin_until(lambda: len(got) >= 51, 60.0)
        stamps = [s for s, _ in got]
        assert all(abs(b - a - 0.1) < 1e-9 for a, b in zip(stamps, stamps[1:]))
        early = [(s, t - t_start) for s, t in got if t - t_start < s / 10.0]
        assert not early, early[:3]
        print('%d states, the last at %.1f s sim, %.3f s wall after the start'
              % (len(got), got[-1][0], got[-1][1] - t_start))


def test_a_sim_started_alone_says_what_its_start_gate_waits_for():
    from diagnostic_msgs.msg import DiagnosticArray
    harness = RosHarness(ShipSimNode, [Parameter('start_delay', value=0.0)])
    try:
        diags = harness.listen(DiagnosticArray, '/diagnostics')
        odoms = harness.listen(Odometry, '/odom')

        def waiting():
            return [s.message for d in diags for s in d.status
                    if s.message.startswith('waiting for')]
        # The probe is the only /odom subscriber (of the 3 wanted); no /rudder_cmd publisher.
        assert harness.spin_until(lambda: waiting(), timeout=60.0)
        assert waiting()[-1] == ('waiting for 3 /odom subscribers (have 1); '
                                 'a /rudder_cmd publisher (have none)')
        assert not odoms
    finally:
        harness.close()


def test_time_limit_halts_at_the_first_state_at_or_past_it():
    # time_limit 0.25 s, period 0.1 s: states 0.0, 0.1, 0.2, 0.3 and then no more (run_batch
    # ends at the first t >= limit too), with the final state's /clock and a halt on /diagnostics.
    harness = RosHarness(ShipSimNode, [Parameter('lockstep_min_subscribers', value=1),
                                       Parameter('start_delay', value=0.0),
                                       Parameter('lockstep_timeout', value=0.2),
                                       Parameter('time_limit', value=0.25)])
    try:
        odoms = harness.listen(Odometry, '/odom')
        clocks = harness.listen(Clock, '/clock')
        cmd = harness.publisher(Float64, '/rudder_cmd')
        assert harness.spin_until(lambda: odoms) and harness.wait_matched(cmd)
        for k in range(1, 6):
            cmd.publish(Float64(data=0.0))
            harness.spin_until(lambda: len(odoms) == k + 1, timeout=0.5)
        harness.spin_for(1.0)                     # 5 lockstep timeouts: still no step
        ns = [o.header.stamp.sec * 10**9 + o.header.stamp.nanosec for o in odoms]
        assert ns == [0, 100_000_000, 200_000_000, 300_000_000]
        assert harness.node.halted and harness.node.diag.message == 'halted: time limit'
        assert (clocks[-1].clock.sec, clocks[-1].clock.nanosec) == (0, 300_000_000)
    finally:
        harness.close()
