"""Scenario files: read as rcl reads them, typos and bad bytes refused in one line."""

import pytest
import yaml

from ship_common.scenario import check_keys, load_scenario, ScenarioError, write_scenario

KNOWN = {'vf_guidance': {'delta', 'theta_0', 'use_sim_time'}, 'mission': {'title'}}


def _file(tmp_path, text, name='s.yaml'):
    path = tmp_path / name
    path.write_bytes(text if isinstance(text, bytes) else text.encode())
    return str(path)


def test_exponent_floats_are_numbers_as_rcl_reads_them(tmp_path):
    # PyYAML (YAML 1.1) makes 1.0e7 and 1e7 strings; rcl's parser reads numbers.
    raw = load_scenario(_file(tmp_path, 'n:\n  ros__parameters:\n    a: 1.0e7\n    b: 1e7\n'
                                        '    c: -2.5E-3\n    d: 6\n    e: 1.0e+7\n    f: 1e7x\n'))
    assert raw['n'] == {'a': 1e7, 'b': 1e7, 'c': -2.5e-3, 'd': 6, 'e': 1e7, 'f': '1e7x'}
    assert type(raw['n']['b']) is float and type(raw['n']['d']) is int


def test_a_key_given_twice_is_an_error(tmp_path):
    path = _file(tmp_path, 'n:\n  ros__parameters:\n    a: 1.0\n    a: 2.0\n')
    with pytest.raises(ScenarioError, match="line 4: key 'a' given twice"):
        load_scenario(path)


def test_non_utf8_file_is_one_line(tmp_path):
    path = _file(tmp_path, b'n:\n  ros__parameters:\n    title: "\xff\xfe"\n')
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    assert str(info.value) == ('cannot read scenario %s: not UTF-8 text (byte 0xff at offset 34)'
                               % path)


def test_yaml_syntax_error_is_one_line(tmp_path):
    with pytest.raises(ScenarioError) as info:
        load_scenario(_file(tmp_path, 'n:\n  ros__parameters: {a: [1, 2\n'))
    assert '\n' not in str(info.value) and 'cannot read scenario' in str(info.value)


@pytest.mark.parametrize('scenario, match', [
    ({'vf_guidance': {'deltaa': 6.5}},
     r'^scenario s.yaml: vf_guidance.deltaa is not a parameter of vf_guidance '
     r'\(did you mean delta\?\)$'),
    ({'vf_guidanse': {'delta': 6.5}},
     r"^scenario s.yaml: unknown section 'vf_guidanse' \(did you mean vf_guidance\?\); "
     r'sections are mission, vf_guidance$'),
    ({'/**': {'use_sim_tme': True}}, r'/\*\*.use_sim_tme is not a parameter of any node'),
    ({'mission': {'zzz': 1}}, r'mission.zzz is not a parameter of mission$'),
])
def test_unknown_sections_and_keys_are_named(scenario, match):
    with pytest.raises(ScenarioError, match=match):
        check_keys(scenario, KNOWN, 's.yaml')


def test_known_keys_pass_and_shared_keys_may_belong_to_any_section():
    check_keys({'/**': {'use_sim_time': True, 'title': 'x'}, 'vf_guidance': {'delta': 6.5}},
               KNOWN, 's.yaml')


def test_written_file_reads_back_as_rcl_parameters(tmp_path):
    scenario = {'/**': {'use_sim_time': True},
                'n': {'a': 6.0, 'b': [1.0, 2.5], 'c': 'text: with colon', 'd': 3, 'e': 1e-7}}
    path = str(tmp_path / 'out.yaml')
    write_scenario(scenario, path)
    with open(path) as f:
        doc = yaml.safe_load(f)
    assert doc['n'] == {'ros__parameters': scenario['n']}
    assert load_scenario(path) == scenario
    assert '6.0' in open(path).read()        # a float stays a float for rclpy
