"""
The suite's configuration, assembled from one scenario file (pure: no rclpy).

Node names and the core parameter classes they take. Both the in-process runner and the
nodes read a scenario through these, so the two cannot drift apart.
"""

import os
from dataclasses import dataclass
from typing import Any

from heading_autopilot.smc import AutopilotParams
from ship_common.params import from_mapping, param, validate_fields
from ship_common.scenario import load_scenario, node_parameters, resolve_scenario
from ship_sim.esso_osaka import ShipParams
from vf_guidance.guidance import GuidanceParams
from waypoint_manager.current_observer import ObserverParams
from waypoint_manager.mission_check import CheckParams
from waypoint_manager.path import PathParams

NODE_SHIP = 'ship_sim'
NODE_WAYPOINTS = 'waypoint_manager'
NODE_GUIDANCE = 'vf_guidance'
NODE_AUTOPILOT = 'heading_autopilot'
NODE_MISSION = 'mission'
SUITE_NODES = (NODE_SHIP, NODE_WAYPOINTS, NODE_GUIDANCE, NODE_AUTOPILOT)


@dataclass(frozen=True)
class MissionParams:
    """Mission-level settings (the ``mission`` section and the sim's control period)."""

    title: str = param('', 'Human-readable title of the scenario')
    time_limit: float = param(1500.0, 'Sim time after which the mission is aborted', 's', 0.0,
                              1e6, low_open=True)
    control_period: float = param(0.1, 'Control period (the sim publishes at this rate)', 's',
                                  0.0, 10.0, low_open=True)

    def __post_init__(self) -> None:
        """Validate every field (finite, in range)."""
        validate_fields(self)


@dataclass(frozen=True)
class SuiteConfig:
    """Everything one mission needs, validated."""

    name: str
    path: str
    mission: MissionParams
    ship: ShipParams
    waypoints: PathParams
    guidance: GuidanceParams
    autopilot: AutopilotParams
    raw: dict[str, dict[str, Any]]
    observer: ObserverParams = ObserverParams()   #: the waypoint manager's current observer
    checks: CheckParams = CheckParams()           #: and its feasibility check


def load_config(name_or_path: str, overrides: dict[str, dict[str, Any]] | None = None
                ) -> SuiteConfig:
    """Load and validate a scenario; ``overrides`` maps node name to parameter values."""
    path = resolve_scenario(name_or_path)
    raw = load_scenario(path)
    for node, values in (overrides or {}).items():
        raw.setdefault(node, {}).update(values)
    ship_vals = node_parameters(raw, NODE_SHIP)
    mission_vals = dict(node_parameters(raw, NODE_MISSION))
    if 'control_period' in ship_vals:
        mission_vals['control_period'] = ship_vals['control_period']
    name = os.path.splitext(os.path.basename(path))[0]
    return SuiteConfig(
        name=name, path=path,
        mission=from_mapping(MissionParams, mission_vals),
        ship=from_mapping(ShipParams, ship_vals),
        waypoints=from_mapping(PathParams, node_parameters(raw, NODE_WAYPOINTS)),
        guidance=from_mapping(GuidanceParams, node_parameters(raw, NODE_GUIDANCE)),
        autopilot=from_mapping(AutopilotParams, node_parameters(raw, NODE_AUTOPILOT)),
        raw=raw,
        observer=from_mapping(ObserverParams, node_parameters(raw, NODE_WAYPOINTS)),
        checks=from_mapping(CheckParams, node_parameters(raw, NODE_WAYPOINTS)))
