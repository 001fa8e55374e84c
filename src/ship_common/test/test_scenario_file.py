"""Scenario files: read as rcl reads them, typos and bad bytes refused in one line."""

import pytest
import yaml

import os

from ship_common.scenario import (check_keys, load_scenario, node_parameters, resolve_scenario,
                                  ScenarioError, write_scenario)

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


SMALL = 'a:\n  ros__parameters: {x: 1.5}\n'


def test_a_name_is_found_on_vf_scenario_path_before_the_source_tree(tmp_path, monkeypatch):
    # A folder of one's own, first on the path, hides a shipped scenario of the same name.
    own = tmp_path / 'own'
    own.mkdir()
    (own / 'paper_straight.yaml').write_text(SMALL)
    (own / 'mine.yaml').write_text(SMALL)
    monkeypatch.setenv('VF_SCENARIO_PATH', str(own))
    assert resolve_scenario('mine') == str(own / 'mine.yaml')
    assert resolve_scenario('mine.yaml') == str(own / 'mine.yaml')
    assert resolve_scenario('paper_straight') == str(own / 'paper_straight.yaml')
    assert load_scenario('mine') == {'a': {'x': 1.5}}
    # Without it the shipped one, from config/scenarios.
    monkeypatch.delenv('VF_SCENARIO_PATH')
    path = resolve_scenario('paper_straight')
    assert path.endswith(os.path.join('scenarios', 'paper_straight.yaml'))
    assert load_scenario('paper_straight')['waypoint_manager']['path_type'] == 'straight'


def test_a_file_path_wins_over_a_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / 'paper_straight.yaml').write_text(SMALL)
    assert resolve_scenario('paper_straight.yaml') == str(tmp_path / 'paper_straight.yaml')
    assert resolve_scenario('paper_straight') != str(tmp_path / 'paper_straight.yaml')


def test_an_unknown_name_says_where_it_looked(tmp_path, monkeypatch):
    monkeypatch.setenv('VF_SCENARIO_PATH', str(tmp_path))
    with pytest.raises(ScenarioError) as info:
        resolve_scenario('no_such_scenario')
    msg = str(info.value)
    assert msg.startswith("scenario 'no_such_scenario' not found (looked in: %s, " % tmp_path)
    assert '\n' not in msg


@pytest.mark.parametrize('text, match', [
    ('- a\n- b\n', 'top level must be a mapping of node names'),
    ('', 'top level must be a mapping of node names'),           # empty file: None
    ('a:\n  x: 1\n', "'a' needs a ros__parameters mapping"),
    ('a:\n  ros__parameters: [1, 2]\n', "'a' needs a ros__parameters mapping"),
    ('a: 3\n', "'a' needs a ros__parameters mapping"),
])
def test_files_that_are_no_parameter_files_are_refused(tmp_path, text, match):
    path = _file(tmp_path, text)
    with pytest.raises(ScenarioError, match=match) as info:
        load_scenario(path)
    assert str(info.value).startswith('scenario %s: ' % path)


def test_a_node_gets_the_shared_keys_then_its_own():
    scenario = {'/**': {'use_sim_time': True, 'control_period': 0.2},
                'ship_sim': {'control_period': 0.05, 'x0': 3.0}}
    assert node_parameters(scenario, 'ship_sim') == {'use_sim_time': True,
                                                     'control_period': 0.05, 'x0': 3.0}
    assert node_parameters(scenario, 'vf_guidance') == {'use_sim_time': True,
                                                        'control_period': 0.2}
    assert node_parameters({}, 'vf_guidance') == {}
    assert scenario['/**']['control_period'] == 0.2          # not changed in place
