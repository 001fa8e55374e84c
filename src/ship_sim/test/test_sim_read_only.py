"""ship_sim refuses at run time what it reads only at start-up (issue 10, fault 2)."""

import pytest
from rclpy.parameter import Parameter

from ship_sim.node import ShipSimNode
from ship_testing.node_harness import RosHarness


def _set(h, name, value):
    return h.node.set_parameters([Parameter(name, value=value)])[0]


@pytest.mark.parametrize('name, value', [
    ('mode', 'realtime'),            # accepted and stalled the mission (0.1 s sim per 2 s)
    ('control_period', 10.0),        # accepted and ignored
    ('real_time_factor', 5.0),
    ('psi0_deg', 0.0),               # the initial state is used once
])
def test_ship_sim_refuses_what_it_reads_only_at_start(name, value):
    with RosHarness(ShipSimNode) as h:
        before = h.node.get_parameter(name).value
        res = _set(h, name, value)
        assert not res.successful and 'read-only' in res.reason
        assert h.node.get_parameter(name).value == before
        assert _set(h, 'current_speed', 0.2).successful     # applied at run time: writable
