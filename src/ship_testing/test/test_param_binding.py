"""ParamBinding on a node: integers for floats, read-only parameters, clear refusals."""

from dataclasses import dataclass

import pytest
from rclpy.node import Node
from rclpy.parameter import Parameter

from ship_ros.node_support import ParamBinding
from ship_common.params import param, ParameterError, validate_fields
from ship_testing.node_harness import RosHarness


@dataclass(frozen=True)
class Gains:
    gain: float = param(1.0, 'A gain', '1/s', 0.0, 10.0, low_open=True)
    points: tuple = param((), 'Points', 'm', -5.0, 5.0)
    count: int = param(3, 'A count', '1', 0, 9)

    def __post_init__(self):
        validate_fields(self)


@dataclass(frozen=True)
class Timing:
    period: float = param(0.1, 'Timer period', 's', 0.0, 1.0, low_open=True, read_only=True)

    def __post_init__(self):
        validate_fields(self)


class TwoBindings(Node):
    def __init__(self, **kwargs):
        super().__init__('binding_test', **kwargs)
        self.gains = ParamBinding(self, Gains)
        self.timing = ParamBinding(self, Timing)


def _set(h, name, value):
    return h.node.set_parameters([Parameter(name, value=value)])[0]


def test_integers_for_floats_at_start_and_at_run_time():
    # rclpy alone refuses delta: 6 from a params file for a double parameter
    with RosHarness(TwoBindings, [Parameter('gain', value=6), Parameter('count', value=4.0),
                                  Parameter('points', value=[1, 2])]) as h:
        assert type(h.node.gains.value.gain) is float and h.node.gains.value.gain == 6.0
        assert h.node.gains.value.count == 4 and h.node.gains.value.points == (1.0, 2.0)
        assert h.node.get_parameter('gain').type_ == Parameter.Type.DOUBLE
        res = _set(h, 'gain', 7)
        assert res.successful, res.reason
        assert h.node.gains.value.gain == 7.0 and h.node.get_parameter('gain').value == 7.0
        # the one pre-set callback passes parameters that are not its own through, once
        assert _set(h, 'use_sim_time', True).successful
        res = _set(h, 'gain', 'x')
        assert not res.successful and 'DOUBLE' in res.reason


def test_a_value_of_the_wrong_type_at_start_is_refused_with_the_name():
    with pytest.raises(ParameterError, match="gain: must be a number, got 'abc'"):
        RosHarness(TwoBindings, [Parameter('gain', value='abc')])


def test_read_only_parameter_is_refused_at_run_time_with_the_reason():
    with RosHarness(TwoBindings, [Parameter('period', value=0.5)]) as h:
        assert h.node.timing.value.period == 0.5            # settable at start
        res = _set(h, 'period', 0.2)
        assert not res.successful and 'read-only parameter: period' in res.reason
        assert h.node.timing.value.period == 0.5
        desc = h.node.describe_parameter('period')
        assert desc.read_only and 'applied at start-up only' in desc.description
        assert not h.node.describe_parameter('gain').read_only
