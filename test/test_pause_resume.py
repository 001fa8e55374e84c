"""In-process: the guidance's ~/pause and ~/resume services, and the autopilot's answer."""

import time

import pytest
from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from std_msgs.msg import Bool, Float64
from std_srvs.srv import Trigger

from heading_autopilot.node import AutopilotNode
from ship_common.angles import wrap_to_pi
from ship_ros.node_support import LATCHED, SERVICE_QOS
from ship_ros.ros_conversions import fill_odometry, fill_path_reference
from ship_testing.node_harness import RosHarness
from vf_guidance.node import GuidanceNode

SIM = [Parameter('use_sim_time', value=True)]   # no /clock: the node clocks stand at 0


@pytest.fixture
def h():
    harness = RosHarness(GuidanceNode, SIM)
    harness.autopilot = AutopilotNode(context=harness.context, parameter_overrides=SIM)
    harness.executor.add_node(harness.autopilot)
    yield harness
    harness.autopilot.destroy_node()
    harness.close()


def call(h, name):
    client = h.probe.create_client(Trigger, name)
    assert client.wait_for_service(timeout_sec=60.0)
    fut = client.call_async(Trigger.Request())
    assert h.spin_until(fut.done)
    return fut.result()


def step(h, odom, ref, k):
    """One lockstep-like state: odometry and its path reference, the ship 5 m to starboard."""
    stamp = k * 100_000_000
    odom.publish(fill_odometry(Odometry(), stamp, 0.04 * k, 5.0, 0.0, 0.4, 0.0, 0.0))
    ref.publish(fill_path_reference(PoseStamped(), stamp, 0.04 * k, 0.0, 0.0))


def test_pause_stops_the_heading_reference_and_the_rudder_goes_amidships_at_once(h):
    odom = h.publisher(Odometry, '/odom')
    ref = h.publisher(PoseStamped, '/path_reference')
    heading = h.listen(Float64, '/heading_ref')
    rudder = h.listen(Float64, '/rudder_cmd')
    paused = h.listen(Bool, '/guidance_paused', LATCHED)
    diags = h.listen(DiagnosticArray, '/diagnostics')
    assert h.wait_matched(odom, 2) and h.wait_matched(ref)
    for k in range(3):
        step(h, odom, ref, k)
        assert h.spin_until(lambda: len(rudder) > k)
    assert len(heading) == 3 and rudder[-1].data != 0.0     # steering to port, off the path

    res = call(h, '/vf_guidance/pause')
    assert res.success and res.message.startswith('now: paused')
    assert h.spin_until(lambda: paused and paused[-1].data)
    n_heading, n_rudder = len(heading), len(rudder)
    # At once, not after the autopilot's input timeout (which cannot come: the node clocks
    # stand at 0 without /clock): amidships, and the pause as the reason.
    assert h.spin_until(lambda: len(rudder) > n_rudder, 30.0)
    assert rudder[-1].data == 0.0
    assert h.autopilot.safe_reason == 'guidance paused'
    refs_taken = []
    add_b = h.node.pairs.add_b
    h.node.pairs.add_b = lambda *a: (refs_taken.append(a[0]), add_b(*a))[1]
    for k in range(3, 6):                        # each state is answered with amidships
        step(h, odom, ref, k)
        assert h.spin_until(lambda: len(rudder) > n_rudder + k - 2, 30.0)
    # The guidance took all three states (the law runs in that callback): no heading.
    assert h.spin_until(lambda: len(refs_taken) == 3 and h.node.stamps.last == 0.5, 30.0)
    assert len(heading) == n_heading
    assert all(r.data == 0.0 for r in rudder[n_rudder:])
    assert h.spin_until(lambda: any(s.message == 'safe output: guidance paused'
                                    for m in diags for s in m.status), 3.0)
    assert call(h, '/vf_guidance/pause').message.startswith('already: paused')

    res = call(h, '/vf_guidance/resume')
    assert res.success and res.message == 'now: guiding'
    assert h.spin_until(lambda: not paused[-1].data)
    n_rudder = len(rudder)
    for k in (6, 7):     # the controller restarts from the measured heading, then steers
        step(h, odom, ref, k)
        assert h.spin_until(lambda: len(rudder) > n_rudder + k - 6)
    assert len(heading) == n_heading + 2
    assert rudder[-1].data != 0.0 and h.autopilot.safe_reason == ''


def pause_jump(law, gap_rule=True):
    """
    Return (largest normal heading step, heading change across a 600 s pause) [rad].

    The ship 5 m to starboard: 30 normal states 0.1 s apart, then 1500 states 0.4 s apart
    while paused (each answered with amidships), then resumed; the change is from the last
    heading before the pause to the first after it. ``gap_rule=False`` sets
    max_integration_step to 3600 s: the law integrates the whole gap in one Euler step, as
    before the rule.
    """
    overrides = [Parameter('guidance_law', value=law)]
    if not gap_rule:
        overrides.append(Parameter('max_integration_step', value=3600.0))
    h = RosHarness(GuidanceNode, SIM + overrides)
    h.autopilot = AutopilotNode(context=h.context, parameter_overrides=SIM)
    h.executor.add_node(h.autopilot)
    try:
        odom = h.publisher(Odometry, '/odom')
        ref = h.publisher(PoseStamped, '/path_reference')
        heading = h.listen(Float64, '/heading_ref')
        rudder = h.listen(Float64, '/rudder_cmd')
        paused = h.listen(Bool, '/guidance_paused', LATCHED)
        assert h.wait_matched(odom, 2) and h.wait_matched(ref)
        for k in range(30):
            step(h, odom, ref, k)
            assert h.spin_until(lambda: len(heading) > k and len(rudder) > k, 30.0)
        normal = max(abs(wrap_to_pi(b.data - a.data))
                     for a, b in zip(heading[10:], heading[11:]))
        last = heading[-1].data
        assert call(h, '/vf_guidance/pause').success
        assert h.spin_until(lambda: paused and paused[-1].data, 30.0)
        t0 = 29 * 100_000_000
        for k in range(1, 1501):
            n = len(rudder)
            odom.publish(fill_odometry(Odometry(), t0 + k * 400_000_000, 1.2, 5.0, 0.0,
                                       0.4, 0.0, 0.0))
            assert h.spin_until(lambda: len(rudder) > n, 30.0)
        n_heading = len(heading)
        assert n_heading == 30
        assert call(h, '/vf_guidance/resume').success
        assert h.spin_until(lambda: not paused[-1].data, 30.0)
        t1 = t0 + 600 * 1_000_000_000
        for k in range(1, 4):
            stamp = t1 + k * 100_000_000
            odom.publish(fill_odometry(Odometry(), stamp, 1.2, 5.0, 0.0, 0.4, 0.0, 0.0))
            ref.publish(fill_path_reference(PoseStamped(), stamp, 1.2, 0.0, 0.0))
            assert h.spin_until(lambda: len(heading) > n_heading + k - 1, 30.0)
        jump = abs(wrap_to_pi(heading[n_heading].data - last))
        return normal, jump
    finally:
        h.autopilot.destroy_node()
        h.close()


@pytest.mark.parametrize('law', ['ilos', 'alos'])
def test_no_heading_jump_after_a_600_s_pause(law):
    """A 600 s pause in sim time: the law's state is frozen over it (the gap rule)."""
    normal, jump = pause_jump(law)
    print('%s: largest normal heading step %.3g rad, after the 600 s pause %.3g rad'
          % (law, normal, jump))
    assert normal > 0.0
    assert jump <= normal


@pytest.mark.parametrize('service', ['/vf_guidance/pause', '/vf_guidance/resume'])
def test_a_burst_of_100_requests_gets_100_answers(h, service):
    """100 requests sent at once, before the node spins: every one is answered (not 10)."""
    client = h.probe.create_client(Trigger, service, qos_profile=SERVICE_QOS)
    assert client.wait_for_service(timeout_sec=30.0)
    t0 = time.monotonic()
    futs = [client.call_async(Trigger.Request()) for _ in range(100)]
    assert h.spin_until(lambda: all(f.done() for f in futs), 60.0), \
        '%d of 100 answered' % sum(f.done() for f in futs)
    print('%s: 100 requests answered in %.3f s' % (service, time.monotonic() - t0))
    assert all(f.result().success for f in futs)
