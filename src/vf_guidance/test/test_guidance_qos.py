"""QoS that meets other people's nodes: a best-effort odometry source, incompatible pairs."""

import math

import pytest
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import Float64

from ship_common.qos import incompatibility, wants_best_effort
from ship_ros.ros_conversions import fill_odometry, fill_path_reference
from ship_testing.node_harness import RosHarness
from vf_guidance.node import GuidanceNode

BEST_EFFORT = QoSProfile(depth=10, reliability=ReliabilityPolicy.BEST_EFFORT)


def _qos_status(diags):
    """Return the newest 'vf_guidance: qos' status received, or None."""
    for msg in reversed(diags):
        for st in msg.status:
            if st.name == 'vf_guidance: qos':
                return st
    return None


def _values(st):
    return {kv.key: kv.value for kv in st.values}


def test_compatibility_rules_are_dds_request_offered():
    assert incompatibility(('best_effort', 'volatile'), ('reliable', 'volatile')) == (
        'reliability: offered best_effort, requested reliable')
    assert incompatibility(('reliable', 'volatile'), ('best_effort', 'volatile')) == ''
    assert incompatibility(('reliable', 'volatile'), ('reliable', 'transient_local')) == (
        'durability: offered volatile, requested transient_local')
    assert incompatibility(('reliable', 'transient_local'), ('reliable', 'volatile')) == ''
    assert incompatibility(('unknown', 'volatile'), ('reliable', 'volatile')) == ''
    assert wants_best_effort('auto', ['reliable', 'best_effort'])
    assert not wants_best_effort('auto', ['reliable'])
    assert not wants_best_effort('reliable', ['best_effort'])
    assert wants_best_effort('best_effort', [])


def test_auto_meets_a_best_effort_odometry_source_and_says_so():
    with RosHarness(GuidanceNode, [Parameter('use_sim_time', value=True)]) as h:
        diags = h.listen(DiagnosticArray, '/diagnostics')
        odom = h.publisher(Odometry, '/odom', BEST_EFFORT)
        ref = h.publisher(PoseStamped, '/path_reference')
        heading = h.listen(Float64, '/heading_ref')
        # A reliable subscription never matches it: the match is the evidence of the switch.
        assert h.wait_matched(odom, timeout=30.0) and h.wait_matched(ref)
        assert h.spin_until(lambda: _qos_status(diags) is not None
                            and 'adapted_1' in _values(_qos_status(diags)), 30.0)
        note = _values(_qos_status(diags))['adapted_1']
        assert note == ('/odom: best-effort publisher (/test_probe): subscription now best '
                        'effort')
        odom.publish(fill_odometry(Odometry(), 1_000_000_000, 10.0, 6.5, 0.0, 0.4, 0.0, 0.0))
        ref.publish(fill_path_reference(PoseStamped(), 1_000_000_000, 10.0, 0.0, 0.0))
        assert h.spin_until(lambda: heading, 30.0)
        assert heading[0].data == pytest.approx(math.radians(135.0))


def test_incompatible_pairs_are_reported_with_both_sides_policies():
    with RosHarness(GuidanceNode, [Parameter('odom_reliability', value='reliable')]) as h:
        diags = h.listen(DiagnosticArray, '/diagnostics')
        h.publisher(Odometry, '/odom', BEST_EFFORT)
        h.listen(Float64, '/heading_ref', QoSProfile(
            depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL))

        def reported():
            st = _qos_status(diags)
            return st is not None and len(
                [k for k in _values(st) if k.startswith('incompatible_')]) == 2
        assert h.spin_until(reported, 30.0)
        st = _qos_status(diags)
        assert st.level == DiagnosticStatus.WARN
        assert st.message == '2 incompatible QoS pair(s)'
        assert sorted(v for k, v in _values(st).items() if k.startswith('incompatible_')) == [
            '/heading_ref: publisher /vf_guidance, subscription /test_probe: durability: '
            'offered volatile, requested transient_local',
            '/odom: publisher /test_probe, subscription /vf_guidance: reliability: offered '
            'best_effort, requested reliable']
