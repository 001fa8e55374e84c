"""
The laboratory's replay of the suite's cores over a bag's recorded odometry.

:func:`load_series` completes the columns a bag's messages give
(:func:`ship_bags.bag_to_series.read_series`) into the mission's time series
(:data:`ship_mission.time_series.COLUMNS`); :func:`replay_guidance` re-runs the guidance and the
autopilot on it and compares them with what the nodes sent.

* The path: the scenario stored in the bag, or one given (``scenario``), else the latched
  /path. With a scenario, leg, theta* and progress are recomputed with the waypoint-manager
  core on the recorded /odom, and the series ends at the state that completed the mission;
  without one, the mission ended at the /odom that preceded the first true /mission_complete.
* y_e: /cross_track_error where recorded, else recomputed from /odom and /path_reference, the
  scenario's path or the /path polyline (eq. 6; see :func:`_recompute_y_e`); y_e_true is eq. (6)
  on the true position (/ground_truth) with the /path_reference of the same stamp.
* beta (the crab angle, from /odom), chi_d, u_r (with the scenario's current) and saturated
  (the scenario's rudder limit) are computed here.
* What the bag cannot give is listed in :attr:`BagSeries.missing` (column -> what it needs);
  those columns are NaN and the metrics that need them are reported missing, never guessed.
"""

import math
import os
import tempfile
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from heading_autopilot.smc import autopilot_step, AutopilotState
from ship_bags.bag_format import BagError
from ship_bags.bag_reader import BagContents, closed_cleanly
from ship_bags.bag_to_series import (first_gap_ns, gaps_ns, holes_ns, MEASURED, path_points,
                                     read_series, RecordedSeries)
from ship_common.angles import wrap_to_pi
from ship_common.frames import current_body
from ship_common.limits import is_saturated, RUDDER_STOP_RAD
from ship_mission.closed_loop import guide_step
from ship_mission.suite_config import load_config, SuiteConfig
from ship_mission.time_series import COLUMNS, TimeSeries
from ship_ros.ros_conversions import heading_to_topic
from vf_guidance.guidance import (crab_angle, cross_track_error, GuidanceParams,
                                  initial_guidance_state)
from waypoint_manager.path import make_path, PathState, StraightPath

NEEDS_SCENARIO = 'the scenario (stored in the bag, or --scenario FILE)'
#: Switching radius of the polyline made of the /path points [m]: legs switch as they end.
POLYLINE_RADIUS = 1e-6


def bag_config(bag: BagContents) -> SuiteConfig | None:
    """Rebuild the scenario configuration stored in the bag (None if the bag has none)."""
    text = bag.scenario.get('scenario_yaml')
    if not text:
        return None
    name = bag.scenario.get('scenario_name', 'scenario')
    with tempfile.TemporaryDirectory() as d:
        path = os.path.join(d, name + '.yaml')
        with open(path, 'w', encoding='utf-8') as f:
            f.write(text)
        return load_config(path)


@dataclass
class BagSeries:
    """A bag, its time series and its scenario, and what the bag could not give."""

    bag: BagContents
    series: TimeSeries
    config: SuiteConfig | None
    stamps_ns: np.ndarray
    missing: dict[str, str] = field(default_factory=dict)   #: column -> what it needs
    sources: dict[str, str] = field(default_factory=dict)   #: column -> where it came from
    placement: dict = field(default_factory=dict)  #: the recorder's report ({} when exact)

    def holes_ns(self) -> list[tuple[int, int]]:
        """Return the sim-time intervals [a, b) where the recorder could not place messages."""
        return holes_ns(self.placement)

    def gaps_ns(self) -> list[tuple[str, str, int, int, int]]:
        """Return (kind, topic, states, first, last [ns]) of each answer lacking or doubled."""
        return gaps_ns(self.placement)

    def first_gap_ns(self) -> int | None:
        """Return the earliest sim time [ns] the bag lacks something at (None: nothing)."""
        return first_gap_ns(self.placement)


def _path_polyline(bag: BagContents) -> StraightPath | None:
    """Return the latched /path as a polyline in NED, or None if there is none."""
    pts = path_points(bag)
    if pts is None:
        return None
    try:
        return StraightPath(np.array(pts), POLYLINE_RADIUS)
    except ValueError as exc:
        raise BagError('%s: /path cannot serve as a path: %s' % (bag.path, exc)) from None


def _recompute_y_e(rec: RecordedSeries, data: dict, n: int, path_core: Any,
                   missing: dict[str, str], sources: dict[str, str]) -> None:
    """
    Fill y_e (eq. 6) where /cross_track_error was not recorded, on the measured position.

    From /path_reference (x_p, y_p, gamma_p of the same stamp) where recorded: exact. Else from
    the scenario's waypoint-manager core: exact. Else from the /path polyline: the signed
    distance to its active segment, which near a waypoint differs from the guidance's y_e (the
    guidance keeps a leg until the circle of acceptance; the polyline switches as it ends).
    """
    x, y = data['x_m'], data['y_m']      # /odom, as the guidance saw it
    if rec.path_reference is not None:
        for i, x_p, y_p, gamma_p in rec.path_reference:
            if i < n and not math.isfinite(data['y_e'][i]):
                data['y_e'][i] = cross_track_error(float(x[i]), float(y[i]), x_p, y_p, gamma_p)
        sources['y_e'] = 'recomputed from /odom and /path_reference (eq. 6)'
    elif path_core is not None:
        st = PathState()
        for i in range(n):
            ref, st = path_core.query(float(x[i]), float(y[i]), st)
            data['y_e'][i] = cross_track_error(float(x[i]), float(y[i]),
                                               ref.x_p, ref.y_p, ref.gamma_p)
        if sources['path'] == '/path':
            sources['y_e'] = ('recomputed from /odom and /path (eq. 6 on the polyline: near '
                              "waypoints it differs from the guidance's y_e)")
        else:
            sources['y_e'] = 'recomputed from /odom and %s (eq. 6)' % sources['path']
    else:
        missing['y_e'] = ('/cross_track_error, or /path_reference, /path or --scenario FILE '
                          'to recompute it')
        return
    del missing['y_e']


def _y_e_true(rec: RecordedSeries, data: dict, n: int, missing: dict[str, str],
              sources: dict[str, str]) -> None:
    """
    Fill y_e_true: eq. (6) on the true position with the /path_reference of the same stamp.

    Without /ground_truth (a bag of exact sensors, or an older one) the truth is /odom and
    y_e_true is y_e.
    """
    if not rec.ground_truth:
        data['y_e_true'] = data['y_e'].copy()
        sources['y_e_true'] = 'y_e (no /ground_truth: /odom is the truth)'
        return
    data['y_e_true'] = np.full(n, np.nan)
    if rec.path_reference is not None:
        for i, x_p, y_p, gamma_p in rec.path_reference:
            if i < n:
                data['y_e_true'][i] = cross_track_error(float(data['x'][i]),
                                                        float(data['y'][i]), x_p, y_p, gamma_p)
        sources['y_e_true'] = 'recomputed from /ground_truth and /path_reference (eq. 6)'
    else:
        missing['y_e_true'] = '/path_reference (with /ground_truth)'


def load_series(path: str, scenario: str | None = None) -> BagSeries:
    """
    Read a mission bag into its time series; raise BagError for bags that cannot serve.

    ``scenario``: a scenario name or file for a bag that stores none (it wins over the
    bag's own).
    """
    rec = read_series(path)
    bag = rec.bag
    stamps = rec.stamps_ns
    odom_log = rec.odom_log_ns
    n = len(stamps)
    nan = np.full(n, np.nan)
    data = {c: rec.data[c] if c in rec.data else nan.copy() for c in COLUMNS}
    missing = dict(rec.missing)
    sources = dict(rec.sources)
    # The cores saw /odom: the crab angle, the path query and the current's share are taken
    # on the measured motion (x_m ...), the same as x ... where there is no /ground_truth.
    cfg = load_config(scenario) if scenario else bag_config(bag)
    min_speed = (cfg.guidance if cfg else GuidanceParams()).min_speed_for_crab
    data['beta'] = np.array([crab_angle(u, v, min_speed)
                             for u, v in zip(data['u_m'], data['v_m'])])
    data['chi_d'] = np.array([wrap_to_pi(p + b) if math.isfinite(p) else np.nan
                              for p, b in zip(data['psi_d'], data['beta'])])
    done = rec.complete_log_ns
    complete = None if done is None else bool(done)
    path_core = make_path(cfg.waypoints) if cfg is not None else _path_polyline(bag)
    if cfg is not None:
        sources['path'] = 'scenario %s' % cfg.name
        st = PathState()
        legs, thetas, progress = [], [], []
        for x, y in zip(data['x_m'], data['y_m']):
            ref, st = path_core.query(float(x), float(y), st)
            legs.append(ref.leg)
            thetas.append(ref.theta)
            progress.append(ref.progress)
            if ref.complete:
                complete = True
                break
        complete = bool(complete)      # the recorded positions never reached the end
        # The series ends at the state that completed the mission (the sim may have stepped
        # once or twice more before its halt arrived).
        n = len(legs)
        stamps, odom_log = stamps[:n], odom_log[:n]
        data = {k: v[:n] for k, v in data.items()}
        data['leg'], data['theta'], data['progress'] = (np.array(legs, float),
                                                        np.array(thetas), np.array(progress))
        vc, bc = cfg.ship.current_speed, math.radians(cfg.ship.current_direction_deg)
        data['u_r'] = data['u_m'] - current_body(vc, bc, data['psi_m'])[0]
        delta_max = cfg.autopilot.delta_max
    else:
        if complete:
            # Ended at the state the first true /mission_complete answered.
            n = max(int(np.searchsorted(odom_log, done[0], side='right')), 1)
            stamps, odom_log = stamps[:n], odom_log[:n]
            data = {k: v[:n] for k, v in data.items()}
        data['leg'] = np.zeros(n)
        for col in ('leg', 'theta', 'progress'):
            missing[col] = NEEDS_SCENARIO
        missing['u_r'] = NEEDS_SCENARIO + ': the current'
        delta_max = RUDDER_STOP_RAD
        if path_core is not None:
            sources['path'] = '/path'
    if 'y_e' in missing:
        _recompute_y_e(rec, data, n, path_core, missing, sources)
    _y_e_true(rec, data, n, missing, sources)
    if complete is None:
        missing['complete'] = '/mission_complete or ' + NEEDS_SCENARIO
    data['saturated'] = is_saturated(data['delta_c'], delta_max).astype(float)
    meta = {'scenario': bag.scenario.get('scenario_name') or (cfg.name if cfg else '')
            or os.path.basename(path.rstrip('/')),
            'title': bag.scenario.get('title', ''), 'bag': path,
            'closed_cleanly': closed_cleanly(bag), 'reader': bag.reader,
            'guidance_law': (cfg.guidance.guidance_law if cfg is not None
                             else bag.scenario.get('guidance_law', ''))}
    ts = TimeSeries(data, bool(complete), float(data['t'][-1]), meta)
    return BagSeries(bag, ts, cfg, stamps, missing, sources, rec.placement)


def replay_guidance(bs: BagSeries) -> dict[str, float]:
    """
    Re-run waypoint manager, guidance and autopilot cores on the recorded /odom.

    The path query and the guidance are the in-process runner's
    (:func:`ship_mission.closed_loop.guide_step`); their heading is compared with the recorded
    /heading_ref (as the ENU yaw the node publishes). The autopilot is fed the recorded
    heading, as the node was (not the recomputed one, so that a guidance difference does not
    show up as an autopilot one), and compared with the recorded /rudder_cmd. Returns the
    largest absolute differences [rad] and the samples compared. It stops at the first
    placement hole of a lagging recorder, or the first state the bag lacks an answer at (the
    autopilot's input from there on is not known), and says so (``stopped_at_s``).
    """
    cfg = bs.config
    if cfg is None:
        raise BagError('cannot replay: the bag stores no scenario (give --scenario FILE)')
    lacking = [t for t, c in (('/heading_ref', 'psi_d'), ('/rudder_cmd', 'delta_c'))
               if c in bs.missing]
    if lacking:
        raise BagError('cannot replay: the bag has no %s to compare with'
                       % ' and no '.join(lacking))
    d = dict(bs.series.data)
    for measured, key in MEASURED:     # the cores read /odom, not the truth
        d[key] = d[measured]
    path_core = make_path(cfg.waypoints)
    pst = PathState()
    ast = AutopilotState()
    lst = initial_guidance_state()
    t_prev = t_prev_g = None
    worst_h = worst_r = 0.0
    compared = 0
    stop_ns = bs.first_gap_ns()
    for i in range(len(bs.series)):
        if stop_ns is not None and bs.stamps_ns[i] >= stop_ns:
            break
        t, x, y, psi = d['t'][i], d['x'][i], d['y'][i], d['psi'][i]
        _, g, pst, lst = guide_step(float(x), float(y), float(d['u'][i]), float(d['v'][i]),
                                    0.0 if t_prev_g is None else float(t) - t_prev_g, pst,
                                    lst, path_core.query, cfg.guidance, float(psi),
                                    float(d['r'][i]))
        t_prev_g = float(t)
        rec_h = d['psi_d'][i]
        if not math.isfinite(rec_h):
            continue
        worst_h = max(worst_h, abs(wrap_to_pi(heading_to_topic(g.psi_d)
                                              - heading_to_topic(float(rec_h)))))
        dt = 0.0 if t_prev is None else max(float(t) - t_prev, 0.0)
        t_prev = float(t)
        out, ast = autopilot_step(ast, float(psi), float(d['r'][i]), float(rec_h), dt,
                                  cfg.autopilot)
        if math.isfinite(d['delta_c'][i]):
            worst_r = max(worst_r, abs(out.delta_c - d['delta_c'][i]))
            compared += 1
    out = {'heading_ref_max_abs_diff_rad': worst_h, 'rudder_cmd_max_abs_diff_rad': worst_r,
           'samples_compared': compared}
    if stop_ns is not None:
        out['stopped_at_s'] = stop_ns * 1e-9
    return out
