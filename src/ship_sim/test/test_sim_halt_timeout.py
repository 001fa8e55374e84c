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
    """One more state per command, a period on; without a command the watchdog waits."""
    for _ in range(3):
        before = sim.last
        assert sim.command() == pytest.approx(before + PERIOD)
    node = sim.h.node
    k, fired = node.k, node.timeouts
    # Three watchdog firings (one per timeout; the deadline only a hang reaches), no step.
    assert sim.h.spin_until(lambda: node.timeouts >= fired + 3, 30.0)
    assert node.k == k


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


def test_after_a_command_a_missing_one_is_waited_for_and_counted():
    with Sim() as sim:
        assert sim.command(0.1) == pytest.approx(PERIOD)
        node = sim.h.node
        n, k, fired = len(sim.odoms), node.k, node.timeouts
        assert sim.h.spin_until(lambda: node.timeouts >= fired + 3, 30.0)
        # A state is only stepped with its own command: three timeouts, no step, no state
        # published (stepping with the last command left the chain one state behind).
        assert node.k == k == 1 and len(sim.odoms) == n
        # Never more often than once a timeout since the start (a loaded machine: fewer).
        assert node.timeouts <= (time.monotonic() - node.wall_start) / TIMEOUT + 1
        # /diagnostics says so, at WARN, with the count.
        assert sim.h.spin_until(lambda: any(
            lv == WARN and m == 'waiting for /rudder_cmd' and int(v['lockstep_timeouts']) >= 3
            for lv, m, v in sim.status()), 30.0)
        # The late command steps that state, one period on, with its own value.
        assert sim.command(0.2) == pytest.approx(2 * PERIOD)
        assert node.cmd == pytest.approx(0.2) and node.k == 2
