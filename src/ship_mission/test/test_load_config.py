"""load_config: defaults for what a scenario leaves out, shared keys, and refused values."""

import dataclasses

import pytest

from heading_autopilot.smc import AutopilotParams
from ship_common.params import ParameterError
from ship_common.scenario import node_parameters, ScenarioError
from ship_mission.suite_config import load_config, MissionParams
from ship_sim.esso_osaka import ShipParams
from vf_guidance.guidance import GuidanceParams
from waypoint_manager.path import PathParams

#: Two legs north (30 m each, R = 6.5 m); nothing else given.
MINIMAL = """waypoint_manager:
  ros__parameters:
    waypoints_ned: [0.0, 0.0, 30.0, 0.0, 60.0, 0.0]
"""


def _scenario(tmp_path, text, name='s.yaml'):
    path = tmp_path / name
    path.write_text(text)
    return str(path)


def test_what_a_scenario_leaves_out_is_the_code_default(tmp_path):
    cfg = load_config(_scenario(tmp_path, MINIMAL, 'two_legs.yaml'))
    assert cfg.name == 'two_legs' and cfg.path == str(tmp_path / 'two_legs.yaml')
    assert cfg.waypoints.waypoints_ned == (0.0, 0.0, 30.0, 0.0, 60.0, 0.0)
    for got, cls in ((cfg.mission, MissionParams), (cfg.ship, ShipParams),
                     (cfg.guidance, GuidanceParams), (cfg.autopilot, AutopilotParams)):
        assert got == cls(), cls.__name__
    others = {f.name: getattr(cfg.waypoints, f.name) for f in dataclasses.fields(PathParams)
              if f.name != 'waypoints_ned'}
    assert others == {f.name: f.default for f in dataclasses.fields(PathParams)
                      if f.name != 'waypoints_ned'}
    # The defaults that matter most, by value (docs/scenarios.md, paper section 6).
    assert cfg.mission.time_limit == 1500.0 and cfg.mission.control_period == 0.1
    assert cfg.guidance.delta == 6.5 and cfg.waypoints.acceptance_radius == 6.5
    assert cfg.ship.current_speed == 0.0


def test_shared_keys_reach_every_section_and_a_section_wins(tmp_path):
    text = MINIMAL + ('/**:\n  ros__parameters: {use_sim_time: true, control_period: 0.2}\n'
                      'vf_guidance:\n  ros__parameters: {delta: 6}\n')
    cfg = load_config(_scenario(tmp_path, text))
    # The sim's control period (ship_sim) is the mission's too.
    assert node_parameters(cfg.raw, 'ship_sim')['control_period'] == 0.2
    assert cfg.mission.control_period == 0.2
    # An integer for a float parameter is a float (as rcl takes it).
    assert cfg.guidance.delta == 6.0 and type(cfg.guidance.delta) is float
    assert type(cfg.raw['vf_guidance']['delta']) is float
    cfg = load_config(_scenario(tmp_path, text + 'ship_sim:\n  ros__parameters: '
                                                 '{control_period: 0.05}\n'))
    assert cfg.mission.control_period == 0.05


def test_overrides_win_over_the_file_and_are_checked_like_it(tmp_path):
    path = _scenario(tmp_path, MINIMAL)
    cfg = load_config(path, {'vf_guidance': {'delta': 13.0}, 'mission': {'time_limit': 60}})
    assert cfg.guidance.delta == 13.0 and cfg.mission.time_limit == 60.0
    with pytest.raises(ScenarioError, match=r'vf_guidance.deltaa is not a parameter of '
                                            r'vf_guidance \(did you mean delta\?\)'):
        load_config(path, {'vf_guidance': {'deltaa': 13.0}})


@pytest.mark.parametrize('extra, name, reason', [
    ('vf_guidance:\n  ros__parameters: {delta: -1.0}\n', 'delta', 'must be > 0'),
    ('vf_guidance:\n  ros__parameters: {delta: .nan}\n', 'delta', 'must be finite'),
    ('vf_guidance:\n  ros__parameters: {delta: abc}\n', 'delta', 'must be a number'),
    ('ship_sim:\n  ros__parameters: {current_speed: -0.1}\n', 'current_speed', 'must be >= 0'),
    ('ship_sim:\n  ros__parameters: {model_variant: wrong}\n', 'model_variant',
     'must be one of'),
    ('mission:\n  ros__parameters: {time_limit: 0}\n', 'time_limit', 'must be > 0'),
    ('mission:\n  ros__parameters: {time_limit: 2.0e6}\n', 'time_limit', 'must be <= 1e+06'),
])
def test_bad_values_are_refused_with_the_parameter_name(tmp_path, extra, name, reason):
    with pytest.raises(ParameterError) as info:
        load_config(_scenario(tmp_path, MINIMAL + extra))
    assert info.value.name == name
    assert info.value.reason.startswith(reason), info.value.reason


@pytest.mark.parametrize('waypoints, reason', [
    ('[0.0, 0.0, 30.0, 0.0, 60.0]', 'needs (north, east) pairs: got an odd number of values (5)'),
    ('[0.0, 0.0, 0.0, 0.0]', 'waypoints 1 and 2 are equal'),
    ('[0.0, 0.0, 3.0, 0.0]', 'leg 1 (waypoint 1 to 2) is 3 m long, shorter than'),
    ('[0.0, 0.0, 30.0]', 'needs at least 4 values, got 3'),
])
def test_bad_waypoint_lists_are_refused(tmp_path, waypoints, reason):
    text = 'waypoint_manager:\n  ros__parameters:\n    waypoints_ned: %s\n' % waypoints
    with pytest.raises(ParameterError) as info:
        load_config(_scenario(tmp_path, text))
    assert info.value.name == 'waypoints_ned'
    assert info.value.reason.startswith(reason), info.value.reason


def test_an_unknown_key_is_refused_before_any_value_is_read(tmp_path):
    # A typo next to a bad value: the typo is named (the value would never have been read).
    text = MINIMAL + 'vf_guidance:\n  ros__parameters: {deltaa: 6.5, theta_0: -1}\n'
    with pytest.raises(ScenarioError, match='vf_guidance.deltaa is not a parameter'):
        load_config(_scenario(tmp_path, text))
    with pytest.raises(ScenarioError, match="unknown section 'shipsim'"):
        load_config(_scenario(tmp_path, MINIMAL + 'shipsim:\n  ros__parameters: {x0: 1}\n'))


def test_a_refused_value_names_the_file_and_the_section_as_an_unknown_key_does(tmp_path):
    path = _scenario(tmp_path, MINIMAL + 'ship_sim:\n  ros__parameters:\n'
                     '    current_speed: fast\n')
    with pytest.raises(ParameterError) as info:
        load_config(path)
    assert str(info.value) == ('scenario %s: ship_sim.current_speed: must be a number, got '
                               "'fast'" % path)
    assert (info.value.name, info.value.where) == ('current_speed', 'scenario %s: ship_sim'
                                                   % path)
