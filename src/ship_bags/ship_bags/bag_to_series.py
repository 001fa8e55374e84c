"""
Mission bags as time series, and the guidance replay.

A bag becomes the columns of :data:`ship_mission.time_series.COLUMNS`, from what it has; the replay
re-runs the cores on a bag's recorded odometry. Any rosbag2 bag with /odom serves, ours or
another recorder's (``ros2 bag record -s mcap``: wall-clock log times, no scenario record).

* Time base: the /odom header stamps (one sample per distinct stamp), never the log times.
* Per-step topics without a stamp (Float64) are put on the nearest preceding /odom by log
  time: our recorder logs them at the sim time of the step they answer, another recorder at
  their arrival, after the state they answer and before the next one (lockstep).
* The path: the scenario stored in the bag, or one given (``scenario``), else the latched
  /path. With a scenario, leg, theta* and progress are recomputed with the waypoint-manager
  core, and the series ends at the state that completed the mission; without one, the mission
  ended at the /odom that preceded the first true /mission_complete.
* y_e: /cross_track_error where recorded, else recomputed from /odom and /path_reference, the
  scenario's path or the /path polyline (eq. 6; see :func:`_recompute_y_e`).
* What the bag cannot give is listed in :attr:`BagSeries.missing` (column -> what it needs);
  those columns are NaN and the metrics that need them are reported missing, never guessed.
"""

import json
import math
import os
import tempfile
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from heading_autopilot.smc import autopilot_step, AutopilotState
from ship_bags.bag_format import BagError
from ship_bags.bag_reader import BagContents, closed_cleanly, read_bag
from ship_common.angles import wrap_to_pi
from ship_common.frames import current_body, pose_ned_from_enu, PoseENU
from ship_common.limits import is_saturated, RUDDER_STOP_RAD
from ship_common.registry import float_columns
from ship_ros.ros_conversions import (heading_from_topic, heading_to_topic,
                                      odometry_to_measurement, path_reference_to_ned)
from ship_mission.closed_loop import guide_step
from ship_mission.suite_config import load_config, SuiteConfig
from ship_mission.time_series import COLUMNS, TimeSeries
from vf_guidance.guidance import (crab_angle, cross_track_error, GuidanceParams,
                                  initial_guidance_state)
from waypoint_manager.path import make_path, PathState, StraightPath

FLOAT_TOPICS = float_columns()   # {topic: column} (ship_common.registry)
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
        return [(int(a), int(b)) for a, b in self.placement.get('holes_ns', [])]

    def gaps_ns(self) -> list[tuple[str, str, int, int, int]]:
        """
        Return (kind, topic, states, first, last [ns]) of each answer lacking or doubled.

        From the recorder's report (``missing``, ``extra``): a state without its answer on a
        topic (kind ``missing``), or with two (``extra``: a state lost), between ``first``
        and ``last`` inclusive.
        """
        out = []
        for kind in ('missing', 'extra'):
            for topic, m in sorted((self.placement.get(kind) or {}).items()):
                try:
                    out.append((kind, topic, int(m['count']), int(m['first_ns']),
                                int(m['last_ns'])))
                except (KeyError, TypeError, ValueError):
                    continue
        return out

    def first_gap_ns(self) -> int | None:
        """Return the earliest sim time [ns] the bag lacks something at (None: nothing)."""
        starts = [a for a, _ in self.holes_ns()] + [g[3] for g in self.gaps_ns()]
        return min(starts) if starts else None


def placement_report(bag: BagContents) -> dict:
    """Return our recorder's placement report stored in the bag ({} when exact or unknown)."""
    custom = bag.metadata.get('custom_data') or {}
    if custom.get('placement') != 'inexact':
        return {}
    try:
        rep = json.loads(custom.get('placement_report', '{}'))
    except ValueError:
        rep = {}
    return rep if isinstance(rep, dict) else {}


def _path_polyline(bag: BagContents) -> StraightPath | None:
    """Return the latched /path (ENU poses) as a polyline in NED, or None if there is none."""
    if '/path' not in bag.topics:
        return None
    last = None
    for _, msg in bag.decode('/path'):
        last = msg
    if last is None or len(last.poses) < 2:
        return None
    pts: list[tuple[float, float]] = []
    for ps in last.poses:
        ned = pose_ned_from_enu(PoseENU(ps.pose.position.x, ps.pose.position.y, 0.0))
        if not pts or (ned.x, ned.y) != pts[-1]:
            pts.append((ned.x, ned.y))
    try:
        return StraightPath(np.array(pts), POLYLINE_RADIUS)
    except ValueError as exc:
        raise BagError('%s: /path cannot serve as a path: %s' % (bag.path, exc)) from None


def _odometry(bag: BagContents, path: str) -> tuple[list, np.ndarray]:
    """Return the decoded /odom as (measurements, log times [ns]), one per distinct stamp."""
    if '/odom' not in bag.topics:
        raise BagError('%s: no /odom topic: not a mission bag' % path)
    meas, logs, seen = [], [], set()
    for log_ns, msg in bag.decode('/odom'):
        try:
            m = odometry_to_measurement(msg)
        except (AttributeError, TypeError, ValueError) as exc:
            raise BagError('%s: /odom is not nav_msgs/Odometry as the suite reads it: %s'
                           % (path, exc)) from None
        if m.stamp_ns in seen:        # a lockstep start may repeat the initial state
            continue
        if meas and m.stamp_ns < meas[-1].stamp_ns:
            raise BagError('%s: /odom header stamps go backwards (%d ns after %d ns, message '
                           '%d): not one mission'
                           % (path, m.stamp_ns, meas[-1].stamp_ns, len(meas)))
        seen.add(m.stamp_ns)
        meas.append(m)
        logs.append(log_ns)
    if not meas:
        raise BagError('%s: /odom has no messages' % path)
    return meas, np.array(logs, dtype=np.int64)


def _recompute_y_e(bag: BagContents, data: dict, stamps: np.ndarray, path_core: Any,
                   missing: dict[str, str], sources: dict[str, str]) -> None:
    """
    Fill y_e (eq. 6) where /cross_track_error was not recorded.

    From /path_reference (x_p, y_p, gamma_p of the same stamp) where recorded: exact. Else from
    the scenario's waypoint-manager core: exact. Else from the /path polyline: the signed
    distance to its active segment, which near a waypoint differs from the guidance's y_e (the
    guidance keeps a leg until the circle of acceptance; the polyline switches as it ends).
    """
    n = len(stamps)
    if '/path_reference' in bag.topics and bag.count('/path_reference'):
        index = {int(s): i for i, s in enumerate(stamps)}
        for _, msg in bag.decode('/path_reference'):
            ref = path_reference_to_ned(msg)
            i = index.get(ref.stamp_ns)
            if i is not None and not math.isfinite(data['y_e'][i]):
                data['y_e'][i] = cross_track_error(float(data['x'][i]), float(data['y'][i]),
                                                   ref.x_p, ref.y_p, ref.gamma_p)
        sources['y_e'] = 'recomputed from /odom and /path_reference (eq. 6)'
    elif path_core is not None:
        st = PathState()
        for i in range(n):
            ref, st = path_core.query(float(data['x'][i]), float(data['y'][i]), st)
            data['y_e'][i] = cross_track_error(float(data['x'][i]), float(data['y'][i]),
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


def _topics_to_read(have: set[str]) -> set[str]:
    """Return the topics the series needs; /path_reference to recompute y_e or y_e_true."""
    need = {'/odom', '/path', '/mission_complete', '/ground_truth', *FLOAT_TOPICS}
    if '/cross_track_error' in have and '/ground_truth' not in have:
        return need
    return need | {'/path_reference'}


MEASURED = (('x_m', 'x'), ('y_m', 'y'), ('psi_m', 'psi'), ('u_m', 'u'), ('v_m', 'v'),
            ('r_m', 'r'))


def _ground_truth(bag: BagContents, data: dict, stamps: np.ndarray, missing: dict[str, str],
                  sources: dict[str, str]) -> None:
    """
    Put the true motion of /ground_truth in x, y, psi, u, v, r and y_e_true (eq. 6).

    The measured columns (x_m ...) keep /odom. Without /ground_truth (a bag of exact sensors,
    or an older one) the truth is /odom itself. y_e_true is eq. (6) on the true position with
    the /path_reference of the same stamp, where recorded.
    """
    if '/ground_truth' not in bag.topics or not bag.count('/ground_truth'):
        data['y_e_true'] = data['y_e'].copy()
        sources['y_e_true'] = 'y_e (no /ground_truth: /odom is the truth)'
        return
    index = {int(v): i for i, v in enumerate(stamps)}
    true = {c: np.full(len(stamps), np.nan) for _, c in MEASURED}
    for _, msg in bag.decode('/ground_truth'):
        m = odometry_to_measurement(msg)
        i = index.get(m.stamp_ns)
        if i is not None:
            for c, v in zip(('x', 'y', 'psi', 'u', 'v', 'r'), m[2:8]):
                true[c][i] = v
    data.update(true)
    for c in true:
        sources[c] = '/ground_truth'
    data['y_e_true'] = np.full(len(stamps), np.nan)
    if '/path_reference' in bag.topics and bag.count('/path_reference'):
        for _, msg in bag.decode('/path_reference'):
            ref = path_reference_to_ned(msg)
            i = index.get(ref.stamp_ns)
            if i is not None:
                data['y_e_true'][i] = cross_track_error(float(data['x'][i]), float(data['y'][i]),
                                                        ref.x_p, ref.y_p, ref.gamma_p)
        sources['y_e_true'] = 'recomputed from /ground_truth and /path_reference (eq. 6)'
    else:
        missing['y_e_true'] = '/path_reference (with /ground_truth)'


def load_series(path: str, scenario: str | None = None) -> BagSeries:
    """
    Read a mission bag into time series; raise BagError for bags that cannot serve.

    ``scenario``: a scenario name or file for a bag that stores none (it wins over the
    bag's own).
    """
    bag = read_bag(path, _topics_to_read)
    meas, odom_log = _odometry(bag, path)
    n = len(meas)
    stamps = np.array([m.stamp_ns for m in meas], dtype=np.int64)
    data = {c: np.full(n, np.nan) for c in COLUMNS}
    for key, idx in (('t', 1), ('x', 2), ('y', 3), ('psi', 4), ('u', 5), ('v', 6), ('r', 7)):
        data[key] = np.array([m[idx] for m in meas], dtype=float)
    for measured, key in MEASURED:
        data[measured] = data[key].copy()     # /odom: what the sensors delivered
    missing: dict[str, str] = {}
    sources = {'t': '/odom header stamps'}
    for topic, col in FLOAT_TOPICS.items():
        if topic not in bag.topics or not bag.count(topic):
            missing[col] = topic
            continue
        sources[col] = topic
        logs, values = zip(*((log_ns, float(msg.data)) for log_ns, msg in bag.decode(topic)))
        # Each on the nearest preceding /odom (by log time); the first of a step counts.
        steps = np.searchsorted(odom_log, np.array(logs, dtype=np.int64), side='right') - 1
        ok = steps >= 0
        first_steps, first = np.unique(steps[ok], return_index=True)
        data[col][first_steps] = np.array(values, dtype=float)[ok][first]
    placement = placement_report(bag)
    for a, b in placement.get('holes_ns', []):
        # The recorder lagged and lost states here: its unstamped messages are not on a step
        # for sure, so they are left out.
        hole = (stamps >= a) & (stamps < b)
        for col in FLOAT_TOPICS.values():
            data[col][hole] = np.nan
    for m in (placement.get('extra') or {}).values():
        # Two answers at a state: the next state was lost, the answers are not on their step
        # for sure: left out from the first such state to the last. (A missing answer is
        # left out already: its column has no value at that state.)
        try:
            hole = (stamps >= int(m['first_ns'])) & (stamps <= int(m['last_ns']))
        except (KeyError, TypeError, ValueError):
            continue
        for col in FLOAT_TOPICS.values():
            data[col][hole] = np.nan
    if 'psi_d' not in missing:
        data['psi_d'] = np.array([heading_from_topic(v) if math.isfinite(v) else np.nan
                                  for v in data['psi_d']])
    cfg = load_config(scenario) if scenario else bag_config(bag)
    min_speed = (cfg.guidance if cfg else GuidanceParams()).min_speed_for_crab
    data['beta'] = np.array([crab_angle(u, v, min_speed) for u, v in zip(data['u'], data['v'])])
    data['chi_d'] = np.array([wrap_to_pi(p + b) if math.isfinite(p) else np.nan
                              for p, b in zip(data['psi_d'], data['beta'])])
    complete = None
    if '/mission_complete' in bag.topics:
        done = [log_ns for log_ns, msg in bag.decode('/mission_complete') if bool(msg.data)]
        complete = bool(done)
    path_core = make_path(cfg.waypoints) if cfg is not None else _path_polyline(bag)
    if cfg is not None:
        sources['path'] = 'scenario %s' % cfg.name
        st = PathState()
        legs, thetas, progress = [], [], []
        for x, y in zip(data['x'], data['y']):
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
        data['u_r'] = data['u'] - current_body(vc, bc, data['psi'])[0]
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
        _recompute_y_e(bag, data, stamps, path_core, missing, sources)
    _ground_truth(bag, data, stamps, missing, sources)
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
    return BagSeries(bag, ts, cfg, stamps, missing, sources, placement)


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
                                    lst, path_core.query, cfg.guidance)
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
