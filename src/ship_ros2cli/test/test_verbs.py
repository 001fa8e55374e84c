"""The verbs' pure parts: the command line, YAML of messages, parameter typing, bag info errors."""

import argparse

import pytest
from std_msgs.msg import Float64, String

from ship_ros2cli import verb_bag
from ship_ros2cli.cli import GROUPS, parser, VERBS
from ship_ros2cli.graph import absolute, hidden, VerbError
from ship_ros2cli.messages import message_class, message_to_yaml
from ship_ros2cli.verb_param import parameter_value


def test_each_verb_group_is_a_module_and_on_the_command_line():
    assert [g.__name__.rsplit('.verb_', 1)[1] for g in GROUPS] == list(VERBS)
    args = parser().parse_args(['param', 'set', '/vf_guidance', 'delta', '-1.0'])
    assert (args.command, args.verb, args.node_name, args.value) == ('param', 'set',
                                                                     '/vf_guidance', '-1.0')
    assert args.timeout == 5.0 and args.spin_time == 3.5 and args.graph
    bag = parser().parse_args(['bag', 'info', 'out/b'])
    assert bag.graph is False and bag.bag_path == 'out/b'


def test_messages_print_as_topic_echo_does():
    assert message_to_yaml(Float64(data=0.5)) == 'data: 0.5\n'
    assert message_to_yaml(String(data='x' * 130)) == 'data: %s...\n' % ('x' * 128)
    assert message_class('std_msgs/msg/Float64') is Float64
    with pytest.raises(VerbError, match='The passed message type is invalid'):
        message_class('Float64')


def test_parameter_values_are_typed_as_ros2_param_set_types_them():
    # rcl_interfaces ParameterType: 1 bool, 2 integer, 3 double, 4 string, 7 integer array,
    # 8 double array.
    assert parameter_value('true').type == 1
    assert (parameter_value('6').type, parameter_value('6').integer_value) == (2, 6)
    assert (parameter_value('6.5').type, parameter_value('6.5').double_value) == (3, 6.5)
    assert (parameter_value('los').type, parameter_value('los').string_value) == (4, 'los')
    assert parameter_value('[1, 2]').type == 7
    assert list(parameter_value('[1, 2.5]').double_array_value) == [1.0, 2.5]


def test_names():
    assert absolute('odom') == '/odom' and absolute('/odom') == '/odom'
    assert hidden('/a/_b') and not hidden('/a/b_c')


def test_bag_info_of_a_missing_bag_says_so(tmp_path):
    missing = str(tmp_path / 'nothere')
    with pytest.raises(VerbError, match="Bag path '%s' does not exist" % missing):
        verb_bag.bag_info(None, argparse.Namespace(bag_path=missing))
    with pytest.raises(VerbError, match='has no .mcap file'):
        verb_bag.bag_info(None, argparse.Namespace(bag_path=str(tmp_path)))
