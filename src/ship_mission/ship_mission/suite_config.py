"""
The suite's configuration, assembled from one scenario file (pure: no rclpy).

Node names and the core parameter classes they take. Both the in-process runner and the
nodes read a scenario through these, so the two cannot drift apart. :data:`SECTION_CLASSES`
says which parameter classes each section of a scenario configures: a key that none of them
has is refused (a typo would otherwise run the default), and values are normalised to their
parameter's type (``delta: 6`` -> 6.0) so that the nodes, whose parameters rclpy types
strictly, get exactly what was checked here (:func:`write_params_file`).

A scenario with first-order waves or sensor noise runs with the autopilot's wave filter and
boundary layer and the guidance's crab-angle filter of :data:`SEA_DEFAULTS` (the notch at the
sea's own peak period), each unless the scenario (or an override) sets that key itself: they
are written into the scenario's values here, so the nodes, the in-process runners and the
bag's scenario record (``SuiteConfig.sea_defaults``) all see them. Calm scenarios are
untouched. The tuning behind them: docs/sensors_and_waves.md.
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
from ship_sim.ship_file import load_ship, scenario_values, ShipFileError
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


#: What a scenario with first-order waves or sensor noise runs with unless it sets the key:
#: the notch (at ``wave_peak_period``, infinitely deep, zeta_d = 4) cascaded with a low-pass
#: at 0.3 rad/s, a boundary layer phi = 20 rad/s, and the crab angle of eq. (43) from the
#: velocity low-passed over 3 s (docs/sensors_and_waves.md, "The autopilot in a sea").
SEA_DEFAULTS: dict[str, dict[str, Any]] = {
    'heading_autopilot': {'wave_filter': 'notch_lowpass', 'wave_filter_depth': 0.0,
                          'wave_filter_width': 4.0, 'wave_filter_cutoff': 0.3, 'phi': 20.0},
    'vf_guidance': {'crab_source': 'filtered', 'crab_filter_tau': 3.0},
}


def sea_defaults(raw: dict[str, dict[str, Any]], sensors: SensorParams, waves: WaveParams
                 ) -> dict[str, dict[str, Any]]:
    """
    Return {section: {key: value}} of :data:`SEA_DEFAULTS` a scenario runs with ({} when calm).

    Only where the sea has first-order waves (yaw or sway) or the sensors are noisy, and only
    the keys the scenario does not set (its section or ``/**``); ``wave_filter_period``
    follows the sea's ``wave_peak_period``.
    """
    if not (sensors.sensor_noise or waves.wave_yaw_rms_deg > 0.0 or waves.wave_sway_rms > 0.0):
        return {}
    out: dict[str, dict[str, Any]] = {}
    for section, values in SEA_DEFAULTS.items():
        given = node_parameters(raw, section)
        wanted = dict(values)
        if section == 'heading_autopilot':
            wanted['wave_filter_period'] = waves.wave_peak_period
        new = {k: v for k, v in wanted.items() if k not in given}
        if new:
            out[section] = new
    return out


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
    #: the :data:`SEA_DEFAULTS` this scenario runs with, ((section, key, value), ...)
    sea_defaults: tuple = ()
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


def with_ship(raw: dict[str, dict[str, Any]], overrides: dict[str, dict[str, Any]] | None
              ) -> dict[str, dict[str, Any]]:
    """
    Put in the values of the ship a scenario names (``ship_sim.ship``, ship_sim.ship_file).

    A ship named by the overrides (``--ship``) sets its values over the scenario's own; a ship
    the scenario file names sets them beneath the file's own keys. Other overrides win both.
    """
    named = (overrides or {}).get(NODE_SHIP, {}).get('ship')
    name = named or node_parameters(raw, NODE_SHIP).get('ship')
    if not name:
        return raw
    try:
        values = scenario_values(load_ship(str(name)), reference=str(name))
    except ShipFileError as exc:
        raise ScenarioError(str(exc)) from None
    for section, vals in values.items():
        own = raw.get(section, {})
        raw[section] = {**own, **vals} if named else {**vals, **own}
    return raw


def load_config(name_or_path: str, overrides: dict[str, dict[str, Any]] | None = None
                ) -> SuiteConfig:
    """
    Load and validate a scenario; ``overrides`` maps node name to parameter values.

    Raises ScenarioError for an unreadable file or an unknown section or key, ParameterError
    for a refused value (both name the offender).
    """
    path = resolve_scenario(name_or_path)
    raw = with_ship(load_scenario(path), overrides)
    for node, values in (overrides or {}).items():
        raw.setdefault(node, {}).update(values)
    known = known_parameters()
    for section, keys in LOAD_TIME_KEYS.items():
        known[section] = known[section] | keys
    check_keys(raw, known, path)
    raw = normalise(raw)
    datum = resolve_geodetic(raw, path)
    ship_vals = node_parameters(raw, NODE_SHIP)
    sea = sea_defaults(raw, from_mapping(SensorParams, ship_vals),
                       from_mapping(WaveParams, ship_vals))
    for sec, values in sea.items():
        raw[sec] = {**raw.get(sec, {}), **values}
    mission_vals = dict(node_parameters(raw, NODE_MISSION))
    if 'control_period' in ship_vals:
        mission_vals['control_period'] = ship_vals['control_period']
    name = os.path.splitext(os.path.basename(path))[0]

    def section(cls: type, node: str, values: dict[str, Any] | None = None) -> Any:
        """Return the parameters of one section; a refused value names the file and section."""
        try:
            return from_mapping(cls, node_parameters(raw, node) if values is None else values)
        except ParameterError as exc:
            raise ParameterError(exc.name, exc.reason,
                                 'scenario %s: %s' % (path, node)) from None
    cfg = SuiteConfig(
        name=name, path=path,
        mission=section(MissionParams, NODE_MISSION, mission_vals),
        ship=section(ShipParams, NODE_SHIP, ship_vals),
        waypoints=section(PathParams, NODE_WAYPOINTS),
        guidance=section(GuidanceParams, NODE_GUIDANCE),
        autopilot=section(AutopilotParams, NODE_AUTOPILOT),
        raw=raw,
        observer=section(ObserverParams, NODE_WAYPOINTS),
        checks=section(CheckParams, NODE_WAYPOINTS),
        sensors=section(SensorParams, NODE_SHIP, ship_vals),
        waves=section(WaveParams, NODE_SHIP, ship_vals),
        sea_defaults=tuple((sec, k, v) for sec, vals in sea.items() for k, v in vals.items()),
        datum=datum)
    try:    # the bounds that need the control period (the sim node checks the same)
        SeaModel(cfg.sensors, cfg.waves, seconds_to_ns(cfg.mission.control_period) * 1e-9)
    except ValueError as exc:
        raise ParameterError('sensor_delay', str(exc), 'scenario %s: %s' % (path, NODE_SHIP)
                             ) from None
    return cfg


def write_params_file(cfg: SuiteConfig, path: str) -> str:
    """Write the checked, normalised scenario as the nodes' ``--params-file``; return ``path``."""
    write_scenario(cfg.raw, path)
    return path
