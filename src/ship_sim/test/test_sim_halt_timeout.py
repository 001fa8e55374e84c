"""In-process tests of the sim node: halting at the final state, and the lockstep watchdog."""

import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Bool, Float64, String

from ship_ros.node_support import LATCHED, WARN
from ship_sim.node import ShipSimNode
from ship_testing.node_harness import RosHarness

TIMEOUT = 0.2   # [s] wall: lockstep_timeout of these tests (2 s by default)
PERIOD = 0.1    # [s] control period (default)


def _stamp(o):
    return o.header.stamp.sec + o.header.stamp.nanosec * 1e-9


class Sim:
    """The sim under test, started, with its probe's topics and latched mission publishers."""

    def __init__(self, **params):
        # /clock with every state, so that a step shows on /clock too
        overrides = {'lockstep_min_subscribers': 1, 'start_delay': 0.0,
                     'lockstep_timeout': TIMEOUT, 'clock_publish_period': 0.0}
        overrides.update(params)
        params = [Parameter(k, value=v) for k, v in overrides.items()]
        self.h = h = RosHarness(ShipSimNode, params)
        self.odoms = []       # (wall time received, message)
        h.probe.create_subscription(Odometry, '/odom',
                                    lambda m: self.odoms.append((time.monotonic(), m)), 100)
        self.clocks = h.listen(Clock, '/clock', 100)
        self.angles = h.listen(Float64, '/rudder_angle', 100)
        self.diags = h.listen(DiagnosticArray, '/diagnostics', 100)
        self.cmd = h.publisher(Float64, '/rudder_cmd')
        self.done = h.publisher(Bool, '/mission_complete', LATCHED)
        self.failed = h.publisher(String, '/mission_failed', LATCHED)
        assert h.wait_matched(self.done) and h.wait_matched(self.failed)
        assert h.spin_until(lambda: self.odoms) and h.wait_matched(self.cmd)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.h.close()

    @property
    def last(self):
        return _stamp(self.odoms[-1][1])

    def command(self, value=0.0):
        """Send a command; return the stamp of the first state published after it."""
        n = len(self.odoms)
        self.cmd.publish(Float64(data=value))
        assert self.h.spin_until(lambda: len(self.odoms) > n, 30.0), 'no state after a command'
        return _stamp(self.odoms[n][1])

    def status(self):
        """The sim's statuses on /diagnostics: (level, message, {key: value}) in order."""
        return [(s.level, s.message, {kv.key: kv.value for kv in s.values})
                for d in self.diags for s in d.status if s.name == 'ship_sim: plant']

    def halted_as(self, message):
        return self.h.spin_until(lambda: any(m == message for _, m, _ in self.status()))

    def halted_steps(self, commands=5):
        """
        Send a halted sim ``commands`` commands; return (steps, watchdog firings) after them.

        Evidence, not a quiet spell: the node has taken every command (its last value is the
        last sent), and its watchdog has had five timeouts' time since its last state; the
        counts are the node's own (a step or a republish is what would publish a state).
        """
        node = self.h.node
        k, fired = node.k, node.timeouts
        for i in range(commands):
            self.cmd.publish(Float64(data=0.1 + 0.01 * i))
        last = 0.1 + 0.01 * (commands - 1)
        assert self.h.spin_until(lambda: node.cmd == pytest.approx(last), 30.0)
        assert self.h.spin_until(lambda: time.monotonic() - node.sent_at > 5 * TIMEOUT, 30.0)
        return node.k - k, node.timeouts - fired


def _goes_on(sim):
    """One more state per command, a period on; and the watchdog steps without commands."""
    for _ in range(3):
        before = sim.last
        assert sim.command() == pytest.approx(before + PERIOD)
    n, c = len(sim.odoms), len(sim.clocks)
    # Three watchdog steps (one per timeout); the deadline only a hang reaches.
    assert sim.h.spin_until(lambda: len(sim.odoms) >= n + 3 and len(sim.clocks) >= c + 3, 30.0)


def test_mission_complete_halts_the_sim_at_the_final_state():
    with Sim() as sim:
        sim.command()
        sim.command()
        sim.done.publish(Bool(data=True))
        assert sim.halted_as('halted: mission complete')
        final = sim.last
        # Neither commands nor the watchdog (5 timeouts) step it any more: no /odom, /clock.
        assert sim.halted_steps() == (0, 0)
        assert sim.last == final >= 2 * PERIOD - 1e-9
        assert sim.h.node.k * PERIOD == pytest.approx(final)


def test_a_false_mission_complete_does_not_halt_it():
    with Sim() as sim:
        sim.done.publish(Bool(data=False))
        sim.h.spin_for(0.1)
        _goes_on(sim)
        assert not sim.h.node.halted


def test_without_halt_on_mission_complete_the_sim_goes_on():
    with Sim(halt_on_mission_complete=False) as sim:
        sim.command()
        sim.done.publish(Bool(data=True))
        sim.failed.publish(String(data='infeasible leg 1'))
        sim.h.spin_for(0.1)
        _goes_on(sim)
        assert not any(m.startswith('halted') for _, m, _ in sim.status())


def test_mission_failed_halts_the_sim_once_it_says_why():
    with Sim() as sim:
        sim.failed.publish(String(data=''))          # '' while the mission stands: no halt
        sim.h.spin_for(0.1)
        _goes_on(sim)
        sim.failed.publish(String(data='passed waypoint 2 at 89 m off the path'))
        assert sim.halted_as('halted: mission failed')
        final = sim.last
        assert sim.halted_steps() == (0, 0)
        assert sim.last == final


def test_before_any_command_the_watchdog_republishes_the_initial_state():
    with Sim() as sim:
        node = sim.h.node
        # The first state, then one every lockstep_timeout (0.2 s, on a 0.02 s tick), never a
        # step: stamp 0, the initial pose, /clock at 0 every time.
        assert sim.h.spin_until(lambda: len(sim.odoms) >= 4 and len(sim.clocks) >= 3, 30.0)
        again = len(sim.odoms) - 1
        # Never more often than once a timeout since the start (a loaded machine: fewer).
        assert node.timeouts <= (time.monotonic() - node.wall_start) / TIMEOUT + 1
        assert all(_stamp(o) == 0.0 for _, o in sim.odoms)
        assert len(sim.clocks) >= 3
        assert all((c.clock.sec, c.clock.nanosec) == (0, 0) for c in sim.clocks)
        first = sim.odoms[0][1].pose.pose
        assert all(o.pose.pose == first for _, o in sim.odoms)
        assert node.k == 0 and again <= node.timeouts


def test_after_a_command_a_missing_one_steps_with_the_last_and_is_counted():
    with Sim() as sim:
        republished = len(sim.odoms) - 1       # before the command (usually none)
        assert sim.command(0.1) == pytest.approx(PERIOD)
        n = len(sim.odoms)                    # the commanded state is odoms[n - 1]
        assert sim.h.spin_until(lambda: len(sim.odoms) >= n + 4, 30.0)
        # Four states without a command, each a control period on and a timeout later.
        got = sim.odoms[n - 1:n + 4]
        assert [_stamp(o) for _, o in got] == pytest.approx([0.1, 0.2, 0.3, 0.4, 0.5])
        # Never more often than once a timeout since the start (a loaded machine: fewer).
        node = sim.h.node
        assert node.timeouts <= (time.monotonic() - node.wall_start) / TIMEOUT + 1
        # Stepped with the last command (0.1 rad): the servo moves the rudder toward it at
        # 23.3 deg/s (0.41 rad/s) after its 0.1 s lag, well off amidships by now.
        assert 0.05 < sim.angles[-1].data <= 0.1 + 1e-9
        # /diagnostics counts them: every step but the commanded one, plus any republishing
        # of the initial state before the command; WARN once there are any.
        assert sim.h.spin_until(lambda: any(int(v.get('lockstep_timeouts', 0)) >= 3
                                            for _, _, v in sim.status()), 3.0)
        running = [(lv, v) for lv, m, v in sim.status() if m == 'running']
        for _, v in running:
            assert int(v['lockstep_timeouts']) == int(v['steps']) - 1 + republished
            assert float(v['rudder_cmd_rad']) == pytest.approx(0.1)
        assert running[-1][0] == WARN
