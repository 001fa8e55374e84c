"""
The suite's configuration, assembled from one scenario file (pure: no rclpy).

Node names and the core parameter classes they take. Both the in-process runner and the
nodes read a scenario through these, so the two cannot drift apart. :data:`SECTION_CLASSES`
says which parameter classes each section of a scenario configures: a key that none of them
has is refused (a typo would otherwise run the default), and values are normalised to their
parameter's type (``delta: 6`` -> 6.0) so that the nodes, whose parameters rclpy types
strictly, get exactly what was checked here (:func:`write_params_file`).
"""

import dataclasses
import os
from dataclasses import dataclass
from typing import Any

from heading_autopilot.settings import AutopilotNodeSettings
from heading_autopilot.smc import AutopilotParams
from ship_common.geodesy import DATUM_KEYS, Datum, GEODETIC_WAYPOINTS_KEY, waypoints_to_ned
from ship_common.node_settings import LifecycleSettings
from ship_common.params import coerce, from_mapping, param, ParameterError, validate_fields
from ship_common.registry import NODES
from ship_common.scenario import (check_keys, load_scenario, node_parameters, resolve_scenario,
                                  ScenarioError, SHARED_KEY, write_scenario)
from ship_common.timeutil import seconds_to_ns
from ship_navsat.settings import NavsatSettings
from ship_sim.esso_osaka import ShipParams
from ship_sim.sensors import SeaModel, SensorParams
from ship_sim.settings import SimNodeSettings
from ship_sim.waves import WaveParams
from vf_guidance.guidance import GuidanceParams
from vf_guidance.settings import GuidanceNodeSettings
from waypoint_manager.current_observer import ObserverParams
from waypoint_manager.mission_check import CheckParams
from waypoint_manager.path import PathParams
from waypoint_manager.settings import WaypointNodeSettings

NODE_SHIP = 'ship_sim'
NODE_WAYPOINTS = 'waypoint_manager'
NODE_GUIDANCE = 'vf_guidance'
NODE_AUTOPILOT = 'heading_autopilot'
NODE_MISSION = 'mission'
NODE_NAVSAT = 'navsat_adapter'    #: started only when the sim publishes GNSS (publish_fix)
SUITE_NODES = tuple(n.name for n in NODES)   # start order (ship_common.registry)

#: Parameters rclpy declares on every node itself; allowed in any node's section and in /**.
ROS_BUILTIN = ('use_sim_time',)


#: Why a run ended at a leg end passed off the path, when the waypoint is not known (a batch).
OFF_PATH_REASON = 'passed a waypoint off the path'


def time_limit_reason(limit: float) -> str:
    """Why a mission ended at its sim-time limit [s] (run_mission, run_batch, the fleet)."""
    return 'sim-time limit %g s reached before completion' % limit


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


#: The parameter classes each scenario section configures, i.e. every ParamBinding of that
#: node (test/test_scenarios.py checks this against the running nodes). All pure: the node
#: settings live beside the cores (``*.settings``), so loading a scenario imports no rclpy.
SECTION_CLASSES: dict[str, tuple[type, ...]] = {
    NODE_MISSION: (MissionParams,),
    NODE_SHIP: (ShipParams, SimNodeSettings, SensorParams, WaveParams, Datum,
                LifecycleSettings),
    NODE_WAYPOINTS: (PathParams, WaypointNodeSettings, ObserverParams, CheckParams,
                     LifecycleSettings),
    NODE_GUIDANCE: (GuidanceParams, GuidanceNodeSettings, LifecycleSettings),
    NODE_AUTOPILOT: (AutopilotParams, AutopilotNodeSettings, LifecycleSettings),
    NODE_NAVSAT: (Datum, NavsatSettings),
}

#: Keys read when the scenario is loaded and turned into node parameters there: no node
#: declares them (:func:`resolve_geodetic`).
LOAD_TIME_KEYS: dict[str, set[str]] = {NODE_WAYPOINTS: {GEODETIC_WAYPOINTS_KEY}}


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
    sensors: SensorParams = SensorParams()        #: the sim's sensors (ship_sim.sensors)
    waves: WaveParams = WaveParams()              #: the sim's sea state (ship_sim.waves)
    datum: Datum | None = None                    #: origin of map, when the scenario gives one


def section_classes(section: str) -> tuple[type, ...]:
    """Return the parameter classes of a scenario section (see :data:`SECTION_CLASSES`)."""
    return SECTION_CLASSES[section]


def section_defaults(section: str) -> dict[str, Any]:
    """Return {parameter: default} of everything a section configures."""
    out: dict[str, Any] = {}
    for cls in section_classes(section):
        out.update({f.name: f.default for f in dataclasses.fields(cls)})
    return out


def known_parameters() -> dict[str, set[str]]:
    """Return {section: names it may hold} for :func:`ship_common.scenario.check_keys`."""
    known = {s: set(section_defaults(s)) for s in SECTION_CLASSES}
    for s in SUITE_NODES + (NODE_NAVSAT,):
        known[s] |= set(ROS_BUILTIN)
    return known


def resolve_geodetic(raw: dict[str, dict[str, Any]], path: str) -> Datum | None:
    """
    Check the datum and turn ``waypoints_geodetic`` into ``waypoints_ned`` (in ``raw``).

    The one place where a scenario's latitudes and longitudes become metres, so that the nodes
    and the in-process runner get the same NED points. The datum lives in the shared ``/**``
    section (every node that reads it sees one origin); ``datum_lat_deg`` and
    ``datum_lon_deg`` are given both or neither. ``waypoints_geodetic`` needs the datum and
    excludes ``waypoints_ned``; the sim's ``publish_fix`` needs the datum. Returns the datum,
    or None when the scenario gives none.

    :raises ScenarioError: a datum key outside ``/**``
    :raises ParameterError: half a datum, a value out of range, both waypoint forms, a
        geodetic route or a fix without a datum
    """
    for section, values in raw.items():
        for key in DATUM_KEYS:
            if section != SHARED_KEY and key in values:
                raise ScenarioError('scenario %s: %s.%s: give the datum in the shared /** '
                                    'section (one origin for every node)' % (path, section, key))
    shared = raw.get(SHARED_KEY, {})
    given = [k for k in DATUM_KEYS[:2] if k in shared]
    if len(given) == 1:
        raise ParameterError(DATUM_KEYS[1] if given[0] == DATUM_KEYS[0] else DATUM_KEYS[0],
                             'missing: %s is given, the datum needs both latitude and '
                             'longitude' % given[0])
    datum = from_mapping(Datum, shared) if given else None
    wp = raw.get(NODE_WAYPOINTS, {})
    if GEODETIC_WAYPOINTS_KEY in wp:
        if datum is None:
            raise ParameterError(GEODETIC_WAYPOINTS_KEY, 'needs the datum (datum_lat_deg, '
                                 'datum_lon_deg in the /** section)')
        if 'waypoints_ned' in wp:
            raise ParameterError(GEODETIC_WAYPOINTS_KEY, 'give waypoints_geodetic or '
                                 'waypoints_ned, not both')
        geo = wp.pop(GEODETIC_WAYPOINTS_KEY)
        if not isinstance(geo, (list, tuple)):
            raise ParameterError(GEODETIC_WAYPOINTS_KEY, 'must be a list [lat, lon, ...] [deg]')
        wp['waypoints_ned'] = waypoints_to_ned(geo, datum)
    if node_parameters(raw, NODE_SHIP).get('publish_fix') and datum is None:
        raise ParameterError('publish_fix', 'needs the datum (datum_lat_deg, datum_lon_deg in '
                             'the /** section): the fix is placed there')
    return datum


def normalise(raw: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
    """Each value in the type of its parameter's default (ints for floats become floats)."""
    defaults = {s: section_defaults(s) for s in SECTION_CLASSES}
    shared: dict[str, Any] = {}
    for d in defaults.values():
        shared = {**d, **shared}
    out = {}
    for section, values in raw.items():
        d = shared if section == SHARED_KEY else defaults.get(section, {})
        out[section] = {k: coerce(v, d[k]) if k in d else v for k, v in values.items()}
    return out


def load_config(name_or_path: str, overrides: dict[str, dict[str, Any]] | None = None
                ) -> SuiteConfig:
    """
    Load and validate a scenario; ``overrides`` maps node name to parameter values.

    Raises ScenarioError for an unreadable file or an unknown section or key, ParameterError
    for a refused value (both name the offender).
    """
    path = resolve_scenario(name_or_path)
    raw = load_scenario(path)
    for node, values in (overrides or {}).items():
        raw.setdefault(node, {}).update(values)
    known = known_parameters()
    for section, keys in LOAD_TIME_KEYS.items():
        known[section] = known[section] | keys
    check_keys(raw, known, path)
    raw = normalise(raw)
    datum = resolve_geodetic(raw, path)
    ship_vals = node_parameters(raw, NODE_SHIP)
    mission_vals = dict(node_parameters(raw, NODE_MISSION))
    if 'control_period' in ship_vals:
        mission_vals['control_period'] = ship_vals['control_period']
    name = os.path.splitext(os.path.basename(path))[0]
    cfg = SuiteConfig(
        name=name, path=path,
        mission=from_mapping(MissionParams, mission_vals),
        ship=from_mapping(ShipParams, ship_vals),
        waypoints=from_mapping(PathParams, node_parameters(raw, NODE_WAYPOINTS)),
        guidance=from_mapping(GuidanceParams, node_parameters(raw, NODE_GUIDANCE)),
        autopilot=from_mapping(AutopilotParams, node_parameters(raw, NODE_AUTOPILOT)),
        raw=raw,
        observer=from_mapping(ObserverParams, node_parameters(raw, NODE_WAYPOINTS)),
        checks=from_mapping(CheckParams, node_parameters(raw, NODE_WAYPOINTS)),
        sensors=from_mapping(SensorParams, ship_vals),
        waves=from_mapping(WaveParams, ship_vals),
        datum=datum)
    try:    # the bounds that need the control period (the sim node checks the same)
        SeaModel(cfg.sensors, cfg.waves, seconds_to_ns(cfg.mission.control_period) * 1e-9)
    except ValueError as exc:
        raise ParameterError('sensor_delay', str(exc)) from None
    return cfg


def write_params_file(cfg: SuiteConfig, path: str) -> str:
    """Write the checked, normalised scenario as the nodes' ``--params-file``; return ``path``."""
    write_scenario(cfg.raw, path)
    return path
