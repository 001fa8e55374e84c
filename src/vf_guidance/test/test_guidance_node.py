"""In-process tests of the guidance node: pairing, frames and signs, safe output, parameters."""

import math
import re

import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from std_msgs.msg import Float64

from ship_ros.ros_conversions import fill_odometry, fill_path_reference
from ship_testing.node_harness import RosHarness
from vf_guidance.node import GuidanceNode


@pytest.fixture
def h():
    # Sim time with no /clock yet: the node's clock stands at 0, so stamps are not stale.
    harness = RosHarness(GuidanceNode, [Parameter('use_sim_time', value=True)])
    yield harness
    harness.close()


def _inputs(h):
    odom = h.publisher(Odometry, '/odom')
    ref = h.publisher(PoseStamped, '/path_reference')
    heading = h.listen(Float64, '/heading_ref')
    cte = h.listen(Float64, '/cross_track_error')
    assert h.wait_matched(odom) and h.wait_matched(ref)
    return odom, ref, heading, cte


def _taken(h):
    """
    Count what the node takes into its pairing: {'odom': n, 'ref': n} from now on.

    A message the node has taken and not paired publishes nothing (the law runs in the same
    callback): the count is the evidence that no heading will come of it, without a quiet spell.
    """
    seen = {'odom': 0, 'ref': 0}
    pairs = h.node.pairs
    add_a, add_b = pairs.add_a, pairs.add_b

    def took(key, add):
        def wrapped(*args):
            seen[key] += 1
            return add(*args)
        return wrapped
    pairs.add_a, pairs.add_b = took('odom', add_a), took('ref', add_b)
    return seen


def _until(h, cond):
    """Spin until ``cond()``, with a deadline only a hang reaches."""
    assert h.spin_until(cond, 30.0)


def test_heading_is_enu_yaw_of_eq_43_and_cte_positive_to_starboard(h):
    odom, ref, heading, cte = _inputs(h)
    # Ship 6.5 m east of a northbound path (starboard), heading north, no sway.
    odom.publish(fill_odometry(Odometry(), 1_000_000_000, 10.0, 6.5, 0.0, 0.4, 0.0, 0.0))
    ref.publish(fill_path_reference(PoseStamped(), 1_000_000_000, 10.0, 0.0, 0.0))
    assert h.spin_until(lambda: heading and cte)
    assert cte[0].data == pytest.approx(6.5)
    # psi_d = -45 deg (NED) -> ENU yaw = 90 + 45 = 135 deg.
    assert heading[0].data == pytest.approx(math.radians(135.0))


def test_reference_and_odometry_are_paired_by_stamp_in_any_order(h):
    odom, ref, heading, cte = _inputs(h)
    seen = _taken(h)
    ref.publish(fill_path_reference(PoseStamped(), 2_000_000_000, 0.0, 0.0, 0.0))
    _until(h, lambda: seen['ref'] == 1)
    assert not heading                                  # waits for its odometry
    odom.publish(fill_odometry(Odometry(), 1_000_000_000, 0.0, -6.5, 0.0, 0.4, 0.0, 0.0))
    _until(h, lambda: seen['odom'] == 1)
    assert not heading                                  # other stamp: no pair
    odom.publish(fill_odometry(Odometry(), 2_000_000_000, 0.0, -6.5, 0.0, 0.4, 0.0, 0.0))
    assert h.spin_until(lambda: heading and cte)
    assert cte[0].data == pytest.approx(-6.5)
    assert heading[0].data == pytest.approx(math.radians(45.0))


def test_nan_odometry_gives_no_heading(h):
    odom, ref, heading, cte = _inputs(h)
    odom.publish(fill_odometry(Odometry(), 1_000_000_000, float('nan'), 0.0, 0.0, 0.4, 0.0,
                               0.0))
    seen = _taken(h)
    ref.publish(fill_path_reference(PoseStamped(), 1_000_000_000, 0.0, 0.0, 0.0))
    _until(h, lambda: h.node.dropped == 1 and seen['ref'] == 1)
    assert not heading and not cte
    assert h.node.dropped == 1


# The descriptor's range (rclpy) or the core's check (ours) answers; both name the parameter.
@pytest.mark.parametrize('name, value, match', [
    ('delta', float('nan'), r'^Parameter delta out of range .* value: nan$'),
    ('delta', 0.0, r'^delta: must be > 0, got 0$'),
    ('theta_0', 0.5, r'^Parameter theta_0 out of range Min: 1.0'),
    ('odom_timeout', -1.0, r'odom_timeout'),
])
def test_bad_parameters_are_refused_at_run_time(h, name, value, match):
    before = h.node.params.value
    res = h.node.set_parameters([Parameter(name, value=value)])[0]
    assert not res.successful
    assert re.search(match, res.reason), res.reason
    assert h.node.params.value == before


def test_good_parameter_is_applied(h):
    res = h.node.set_parameters([Parameter('delta', value=13.0)])[0]
    assert res.successful
    assert h.node.params.value.delta == 13.0


def _diag_values(msgs):
    return [{kv.key: kv.value for kv in st.values} | {'_message': st.message}
            for m in msgs for st in m.status]


def test_law_change_at_run_time_resets_the_state_and_says_so(h):
    from diagnostic_msgs.msg import DiagnosticArray
    diags = h.listen(DiagnosticArray, '/diagnostics')
    odom, ref, heading, cte = _inputs(h)
    assert h.node.set_parameters([Parameter('guidance_law', value='ilos')])[0].successful
    # Two evaluations 1 s apart 6.5 m to starboard: y_int = 0.5 s (hand value, see the laws'
    # tests), psi_d = -atan(6.55/6.5) = -0.789230 rad NED -> ENU yaw pi/2 + 0.789230.
    for k in (1, 2):
        odom.publish(fill_odometry(Odometry(), k * 1_000_000_000, 0.0, 6.5, 0.0, 0.4, 0.0, 0.0))
        ref.publish(fill_path_reference(PoseStamped(), k * 1_000_000_000, 0.0, 0.0, 0.0))
        assert h.spin_until(lambda: len(heading) >= k)
    assert h.node.law_state.y_int == pytest.approx(0.5)
    assert heading[1].data == pytest.approx(0.5 * math.pi + 0.789230, abs=1e-6)
    res = h.node.set_parameters([Parameter('guidance_law', value='alos')])[0]
    assert res.successful
    assert h.node.law_state.y_int == 0.0 and h.node.law_t is None
    assert h.spin_until(lambda: any('ilos -> alos' in d.get('law_change', '')
                                    for d in _diag_values(diags)))
    assert any(d.get('guidance_law') == 'alos' for d in _diag_values(diags))
    # Another parameter of the same law keeps the state.
    h.node.law_state = h.node.law_state._replace(beta_hat=0.1)
    assert h.node.set_parameters([Parameter('alos_gamma', value=0.001)])[0].successful
    assert h.node.law_state.beta_hat == 0.1


@pytest.mark.parametrize('name, value', [('guidance_law', 'pid'), ('crab_source', 'gps'),
                                         ('ilos_kappa', float('nan'))])
def test_bad_law_parameters_are_refused_at_run_time(h, name, value):
    res = h.node.set_parameters([Parameter(name, value=value)])[0]
    assert not res.successful and name in res.reason
    assert h.node.params.value.guidance_law == 'vector_field'


def _zero_quaternion(msg, pose):
    o = pose.orientation
    o.x = o.y = o.z = o.w = 0.0
    return msg


def test_a_zero_quaternion_on_odometry_gives_no_heading_and_says_why(h):
    odom, ref, heading, cte = _inputs(h)
    # Read as yaw 0 (east) it turned a northbound ship on a northbound path hard to port.
    msg = fill_odometry(Odometry(), 1_000_000_000, 10.0, 0.0, 0.0, 0.4, 0.0, 0.0)
    seen = _taken(h)
    odom.publish(_zero_quaternion(msg, msg.pose.pose))
    ref.publish(fill_path_reference(PoseStamped(), 1_000_000_000, 10.0, 0.0, 0.0))
    _until(h, lambda: h.node.dropped == 1 and seen['ref'] == 1)
    assert not heading and not cte
    assert h.node.dropped == 1
    assert h.node.diag.message.startswith('dropped odometry: zero orientation quaternion')


def test_a_zero_quaternion_on_the_path_reference_is_refused(h):
    odom, ref, heading, cte = _inputs(h)
    odom.publish(fill_odometry(Odometry(), 1_000_000_000, 10.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    msg = fill_path_reference(PoseStamped(), 1_000_000_000, 10.0, 0.0, 0.0)
    seen = _taken(h)
    ref.publish(_zero_quaternion(msg, msg.pose))
    _until(h, lambda: h.node.dropped == 1 and seen['odom'] == 1)
    assert not heading and not cte
    assert h.node.diag.message.startswith('dropped path reference: zero orientation')


def test_a_non_unit_quaternion_is_normalised_and_counted(h):
    odom, ref, heading, cte = _inputs(h)
    msg = fill_odometry(Odometry(), 1_000_000_000, 10.0, 6.5, 0.0, 0.4, 0.0, 0.0)
    o = msg.pose.pose.orientation
    o.z, o.w = 3.0 * o.z, 3.0 * o.w
    odom.publish(msg)
    ref.publish(fill_path_reference(PoseStamped(), 1_000_000_000, 10.0, 0.0, 0.0))
    assert h.spin_until(lambda: heading and cte)
    assert heading[0].data == pytest.approx(math.radians(135.0))   # as with the unit one
    assert h.node.normalised == 1
    assert h.node.diag.values['normalised_quaternions'] == 1


@pytest.mark.parametrize('x', [1e308, -1e308, 2e7])
def test_positions_of_absurd_magnitude_publish_nothing(h, x):
    odom, ref, heading, cte = _inputs(h)
    # 1e308 used to give y_e = inf on /cross_track_error.
    odom.publish(fill_odometry(Odometry(), 1_000_000_000, x, x, 0.0, 0.4, 0.0, 0.0))
    ref.publish(fill_path_reference(PoseStamped(), 1_000_000_000, 0.0, 0.0, 0.0))
    odom.publish(fill_odometry(Odometry(), 1_100_000_000, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    ref.publish(fill_path_reference(PoseStamped(), 1_100_000_000, x, -x, 0.0))
    _until(h, lambda: h.node.dropped == 2)
    assert not heading and not cte
    assert h.node.dropped == 2
    assert 'beyond +-1e+07 m' in h.node.diag.message


def test_odometry_stamped_far_ahead_or_backwards_is_dropped(h):
    odom, ref, heading, cte = _inputs(h)
    seen = _taken(h)
    stamps = (1_000_000_000, 2_000_000_000_000_000_000, 1_100_000_000, 1_050_000_000)
    for k, stamp in enumerate(stamps):
        odom.publish(fill_odometry(Odometry(), stamp, 10.0, 6.5, 0.0, 0.4, 0.0, 0.0))
        ref.publish(fill_path_reference(PoseStamped(), stamp, 10.0, 0.0, 0.0))
        _until(h, lambda: seen['ref'] == k + 1 and seen['odom'] + h.node.dropped == k + 1)
    _until(h, lambda: len(heading) >= 2)
    # 1 s and 1.1 s answered: 2e9 s jumped and did not become the reference, so 1.1 s
    # follows 1 s; 1.05 s then went backwards.
    assert len(heading) == 2
    assert h.node.dropped == 2
    assert 'went backwards' in h.node.diag.message
    assert h.node.refused_stamps == 2


def _pair(odom, ref, stamp_ns):
    odom.publish(fill_odometry(Odometry(), stamp_ns, 0.0, -6.5, 0.0, 0.4, 0.0, 0.0))
    ref.publish(fill_path_reference(PoseStamped(), stamp_ns, 0.0, 0.0, 0.0))


def test_odom_timeout_is_judged_from_stamps_with_no_clock_and_from_a_clock_ahead(h):
    from rosgraph_msgs.msg import Clock
    odom, ref, heading, cte = _inputs(h)
    clock = h.publisher(Clock, '/clock')
    assert h.wait_matched(clock)
    # No /clock at all (the sim publishes it sparsely): stamps 100 s ahead of the node clock
    # (0) are the newest data, hence fresh.
    for k in range(3):
        _pair(odom, ref, 100_000_000_000 + k * 100_000_000)
        assert h.spin_until(lambda: len(heading) == k + 1)
    assert h.node.diag.message == 'guiding'
    # Still no /clock: an odometry whose reference comes only after a state 1.2 s newer has
    # arrived is stale by the data's own time, and gives no heading.
    seen = _taken(h)
    odom.publish(fill_odometry(Odometry(), 100_300_000_000, 0.0, -6.5, 0.0, 0.4, 0.0, 0.0))
    odom.publish(fill_odometry(Odometry(), 101_000_000_000, 0.0, -6.5, 0.0, 0.4, 0.0, 0.0))
    odom.publish(fill_odometry(Odometry(), 101_500_000_000, 0.0, -6.5, 0.0, 0.4, 0.0, 0.0))
    _until(h, lambda: seen['odom'] == 3)
    ref.publish(fill_path_reference(PoseStamped(), 100_300_000_000, 0.0, 0.0, 0.0))
    _until(h, lambda: seen['ref'] == 1)
    assert len(heading) == 3
    ref.publish(fill_path_reference(PoseStamped(), 101_500_000_000, 0.0, 0.0, 0.0))
    assert h.spin_until(lambda: len(heading) == 4)
    # A /clock 1.5 s past the last stamp (odom_timeout 1 s): stale, no heading reference.
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = 103, 0
    clock.publish(msg)
    assert h.spin_until(lambda: h.node.diag.message == 'stale odometry: no heading reference')
    assert h.node.stale
    # A pair stamped 1.2 s behind that clock is stale too: still no heading.
    _pair(odom, ref, 101_800_000_000)
    _until(h, lambda: seen['ref'] == 3 and seen['odom'] == 4)
    assert len(heading) == 4
    # A pair 0.9 s behind it is within odom_timeout: the heading resumes.
    _pair(odom, ref, 102_100_000_000)
    assert h.spin_until(lambda: len(heading) == 5)
    assert not h.node.stale and h.node.diag.message == 'guiding'


def test_a_law_switch_at_run_time_is_bumpless_and_says_so(h):
    # 2 m to starboard of a path north, no crab: vector field psi = -atan((2/6.5)^1.8), LOS
    # psi = -atan(2/6.5) (NED). After the switch the first command is the vector field's,
    # then the offset ramps out over change_ramp_time = 1 s (steps of 0.1 s: 10 % a step).
    from diagnostic_msgs.msg import DiagnosticArray
    diags = h.listen(DiagnosticArray, '/diagnostics')
    odom, ref, heading, cte = _inputs(h)
    assert h.node.set_parameters([Parameter('change_ramp_time', value=1.0),
                                  Parameter('crab_source', value='none')])[0].successful
    vf, los = -math.atan((2.0 / 6.5) ** 1.8), -math.atan(2.0 / 6.5)
    want = [vf, vf, vf] + [los + (1.0 - 0.1 * k) * (vf - los) for k in range(1, 11)] + [los]
    for k in range(len(want)):
        if k == 2:
            assert h.node.set_parameters([Parameter('guidance_law', value='los')])[0].successful
        t_ns = (k + 1) * 100_000_000
        odom.publish(fill_odometry(Odometry(), t_ns, 0.0, 2.0, 0.0, 0.41, 0.0, 0.0))
        ref.publish(fill_path_reference(PoseStamped(), t_ns, 0.0, 0.0, 0.0))
        assert h.spin_until(lambda: len(heading) > k)
    # ENU yaw = pi/2 - psi (NED). The switch's own step has dt = 0 (the new law's first).
    got = [0.5 * math.pi - m.data for m in heading]
    assert got == pytest.approx(want, abs=1e-9)
    assert h.spin_until(lambda: any('ramped from the old set-up over 1 s' in
                                    d.get('law_change', '') for d in _diag_values(diags)))
