"""Scenario files: they load, they are valid, and they equal the code defaults where they may."""

import dataclasses
import glob
import os

import pytest

from ship_mission.suite_config import known_parameters, load_config, SUITE_NODES

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = sorted(glob.glob(os.path.join(ROOT, 'config', 'scenarios', '*.yaml')))
# Keys that are the scenario's choice, not a default: they may differ from the code.
CHOICES = {'current_speed', 'current_direction_deg', 'path_type', 'model_variant', 'title',
           'time_limit'}
# Deliberate, commented departures from a default, per scenario.
DEPARTURES = {'paper_curved': {'ref_omega'}, 'hard_start': {'y0', 'psi0_deg'},
              'short_two_legs': {'waypoints_ned'}}


def test_there_are_the_four_scenarios():
    names = {os.path.basename(p)[:-5] for p in SCENARIOS}
    assert {'paper_straight', 'paper_curved', 'no_current', 'cross_current'} <= names


@pytest.mark.parametrize('path', SCENARIOS, ids=lambda p: os.path.basename(p))
def test_scenario_values_equal_code_defaults(path):
    cfg = load_config(path)
    name = os.path.basename(path)[:-5]
    # The suite's own departures in a sea (suite_config.SEA_DEFAULTS), listed by the config.
    allowed = CHOICES | DEPARTURES.get(name, set()) | {k for _, k, _ in cfg.sea_defaults}
    for section in (cfg.mission, cfg.ship, cfg.waypoints, cfg.guidance, cfg.autopilot,
                    cfg.observer, cfg.checks):
        for f in dataclasses.fields(section):
            if f.name in allowed:
                continue
            assert getattr(section, f.name) == pytest.approx(f.default), (
                '%s: %s = %r differs from the code default %r'
                % (name, f.name, getattr(section, f.name), f.default))


def test_paper_current_interpretation_is_written_in_the_file():
    with open(os.path.join(ROOT, 'config', 'scenarios', 'paper_straight.yaml')) as f:
        text = f.read()
    assert 'beta_c = 180 deg' in text and 'toward 0 deg' in text
    cfg = load_config('paper_straight')
    assert cfg.ship.current_speed == 0.4 and cfg.ship.current_direction_deg == 0.0


def test_every_scenario_key_is_a_parameter_of_the_node_that_reads_it():
    # load_config refuses unknown sections and keys (from mission.SECTION_CLASSES); the
    # registry itself must be what the nodes declare, or a typo check would refuse good keys
    # or pass bad ones.
    from heading_autopilot.node import AutopilotNode
    from ship_testing.node_harness import RosHarness
    from ship_sim.node import ShipSimNode
    from vf_guidance.node import GuidanceNode
    from waypoint_manager.node import WaypointManagerNode

    known = known_parameters()
    for path in SCENARIOS:
        raw = load_config(path).raw
        assert set(raw) <= set(known) | {'/**'}
    nodes = {'ship_sim': ShipSimNode, 'waypoint_manager': WaypointManagerNode,
             'vf_guidance': GuidanceNode, 'heading_autopilot': AutopilotNode}
    assert set(nodes) == set(SUITE_NODES)
    for name, factory in nodes.items():
        with RosHarness(factory) as h:
            declared = set(h.node.list_parameters([], 0).names)
        declared -= {'start_type_description_service'}
        assert declared == known[name], (name, declared ^ known[name])
