"""A node's own parameters refused as run_mission refuses them: typos, bad files, exponents."""

import re
import subprocess
import sys

import pytest
from rclpy.exceptions import ParameterNotDeclaredException
from rclpy.parameter import Parameter

from ship_ros.node_support import unknown_parameters
from ship_testing.node_harness import RosHarness
from vf_guidance.node import GuidanceNode

#: A deadline only a hung process reaches.
HANG = 120


@pytest.fixture(scope='module')
def h():
    harness = RosHarness(GuidanceNode)
    yield harness
    harness.close()


def _start(*ros_args):
    """Start the guidance node by hand; it must end at once (exit code, stderr lines)."""
    p = subprocess.run([sys.executable, '-m', 'vf_guidance.node', '--ros-args', *ros_args],
                       capture_output=True, text=True, timeout=HANG)
    return p.returncode, p.stderr.strip().splitlines()


def test_param_set_of_an_undeclared_parameter_names_it(h):
    # rclpy's own reason was 'Invalid access to undeclared parameter(s): []'.
    with pytest.raises(ParameterNotDeclaredException,
                       match=r'^nosuch: not a parameter of /vf_guidance$'):
        h.node.set_parameters([Parameter('nosuch', value=1.0)])
    with pytest.raises(ParameterNotDeclaredException, match=r'did you mean delta\?'):
        h.node.set_parameters([Parameter('deltaa', value=1.0)])


@pytest.mark.parametrize('text, ok, match', [
    ('1e7', False, r'delta out of range Min: 0.0, Max: 10000.0, value: 10000000.0'),
    ('2.5e1', True, ''),
    ('1e', False, r'expected .Type.DOUBLE. got .Type.STRING.'),   # not a number: refused
])
def test_a_float_in_exponent_form_given_as_text_is_read_as_a_number(h, text, ok, match):
    # ros2cli's ``param set /vf_guidance delta 1e7`` sends the string '1e7' (YAML 1.1).
    res = h.node.set_parameters([Parameter('delta', value=text)])[0]
    assert res.successful == ok, res.reason
    if ok:
        assert h.node.params.value.delta == 25.0
        assert h.node.set_parameters([Parameter('delta', value=6.5)])[0].successful
    else:
        assert match and re.search(match, res.reason), res.reason


def test_unknown_parameters_are_those_of_the_nodes_own_sections_and_of_p(h, tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text('/**:\n  ros__parameters:\n    waypoints_ned: [0, 0, 1, 0]\n'
                 'vf_guidance:\n  ros__parameters:\n    delta: 6.0\n    kapa: 1.0\n'
                 'ship_sim:\n  ros__parameters:\n    other: 1\n')
    argv = ['x', '--ros-args', '-p', 'deltaa:=3', '--params-file', str(f), '-p', 'delta:=5']
    assert unknown_parameters(h.node, argv) == ['deltaa', 'kapa']


@pytest.mark.parametrize('args, match', [
    (['-p', 'deltaa:=3'], r'^parameter refused: deltaa: not a parameter of /vf_guidance '
                          r'\(did you mean delta\?\)$'),
    (['-p', 'delta:=1e7'], r'^parameter refused: .*delta out of range'),
])
def test_a_hand_started_node_refuses_an_unknown_or_bad_parameter_with_exit_2(args, match):
    rc, err = _start(*args)
    assert rc == 2, err
    assert 'Traceback' not in '\n'.join(err)
    assert re.search(match, err[-1]), err


def test_a_typo_in_the_params_file_and_a_malformed_file_are_one_line_with_exit_2(tmp_path):
    typo = tmp_path / 'typo.yaml'
    typo.write_text('vf_guidance:\n  ros__parameters:\n    deltaa: 3.0\n'
                    '/**:\n  ros__parameters:\n    waypoints_ned: [0, 0, 1, 0]\n')
    rc, err = _start('--params-file', str(typo))
    assert rc == 2 and err[-1].endswith('deltaa: not a parameter of /vf_guidance '
                                        '(did you mean delta?)'), err
    bad = tmp_path / 'bad.yaml'
    bad.write_text('vf_guidance:\n  ros__parameters:\n    delta: [1,\n')
    rc, err = _start('--params-file', str(bad))
    assert rc == 2, err
    assert 'Traceback' not in '\n'.join(err) and 'RCLError' not in '\n'.join(err)
    assert err[-1].startswith('cannot start: ') and "Couldn't parse params file" in err[-1]
