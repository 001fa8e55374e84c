"""The node-test harness gives its claimed domain back on every path (issue 15)."""

from dataclasses import dataclass

import pytest
from rclpy.exceptions import InvalidParameterValueException
from rclpy.node import Node
from rclpy.parameter import Parameter

from ship_common import domains
from ship_ros.node_support import ParamBinding
from ship_common.params import param, ParameterError, validate_fields
from ship_testing.node_harness import RosHarness


@dataclass(frozen=True)
class Gains:
    gain: float = param(1.0, 'A gain', '1/s', 0.0, 10.0, low_open=True)

    def __post_init__(self):
        validate_fields(self)


class TwoBindings(Node):
    def __init__(self, **kwargs):
        super().__init__('release_test', **kwargs)
        self.gains = ParamBinding(self, Gains)


def test_a_node_that_refuses_its_parameters_releases_the_domain():
    held = set(domains._HELD)
    with pytest.raises((ParameterError, InvalidParameterValueException)):
        RosHarness(TwoBindings, [Parameter('gain', value=-1.0)])
    assert set(domains._HELD) == held


def test_close_releases_the_domain_and_can_run_twice():
    held = set(domains._HELD)
    h = RosHarness(TwoBindings)
    assert h.domain_id in domains._HELD
    h.close()
    h.close()
    assert set(domains._HELD) == held
