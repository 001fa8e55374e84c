"""
Mission bags as time series, and the guidance replay.

A bag becomes the columns of :data:`mission_tools.batch.COLUMNS`; the replay re-runs the cores
on a bag's recorded odometry.

Per-step topics without a stamp (Float64) are put on the control step of their log time (the
recorder logs at the sim time of the step being answered). With the scenario stored in the bag,
the series ends at the state that completed the mission. Leg, theta* and progress are
recomputed from the recorded positions with the waypoint-manager core and the scenario stored in
the bag; speed through the water from the recorded velocity over ground and the current.
"""

import math
import os
import tempfile
from dataclasses import dataclass

import numpy as np

from heading_autopilot.smc import autopilot_step, AutopilotState
from mission_tools.bag_io import (BagContents, BagError, closed_cleanly, decode_float64,
                                  decode_odometry, iter_decoded, read_bag)
from mission_tools.batch import COLUMNS, TimeSeries
from mission_tools.mission import load_config, SuiteConfig
from ship_common.angles import wrap_to_pi
from ship_common.ros_conversions import (heading_from_topic, heading_to_topic,
                                         measurement_from_fields)
from vf_guidance.guidance import crab_angle, guidance, initial_guidance_state
from waypoint_manager.path import make_path, PathState

FLOAT_TOPICS = {'/rudder_cmd': 'delta_c', '/rudder_angle': 'delta', '/cross_track_error': 'y_e',
                '/heading_ref': 'psi_d', '/shaft_speed': 'n'}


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
    """A bag, its time series and its scenario."""

    bag: BagContents
    series: TimeSeries
    config: SuiteConfig | None
    stamps_ns: np.ndarray


def load_series(path: str) -> BagSeries:
    """Read a mission bag into time series; raise BagError for bags that cannot serve."""
    bag = read_bag(path)
    if '/odom' not in bag.topics:
        raise BagError('%s: no /odom topic: not a mission bag' % path)
    meas = [measurement_from_fields(*decode_odometry(data))
            for topic, _, data in bag.messages if topic == '/odom']
    if not meas:
        raise BagError('%s: /odom has no messages' % path)
    # Keep one sample per stamp (a lockstep start may repeat the initial state).
    by_stamp: dict[int, int] = {}
    uniq = []
    for m in meas:
        if m.stamp_ns not in by_stamp:
            by_stamp[m.stamp_ns] = len(uniq)
            uniq.append(m)
    stamps = np.array([m.stamp_ns for m in uniq], dtype=np.int64)
    n = len(uniq)
    index = {int(s): i for i, s in enumerate(stamps)}
    data = {c: np.full(n, np.nan) for c in COLUMNS}
    for key, idx in (('t', 1), ('x', 2), ('y', 3), ('psi', 4), ('u', 5), ('v', 6), ('r', 7)):
        data[key] = np.array([m[idx] for m in uniq], dtype=float)
    for topic, col in FLOAT_TOPICS.items():
        if topic not in bag.topics:
            continue
        filled = np.zeros(n, dtype=bool)
        for t, ts, raw in bag.messages:
            if t != topic:
                continue
            i = index.get(ts)
            if i is None:                         # not on a step: the step before it
                i = int(np.searchsorted(stamps, ts, side='right')) - 1
            if 0 <= i < n and not filled[i]:
                data[col][i] = decode_float64(raw)
                filled[i] = True
    if '/heading_ref' in bag.topics:
        data['psi_d'] = np.array([heading_from_topic(v) if math.isfinite(v) else np.nan
                                  for v in data['psi_d']])
    cfg = bag_config(bag)
    min_speed = cfg.guidance.min_speed_for_crab if cfg else 0.0
    data['beta'] = np.array([crab_angle(u, v, min_speed) for u, v in zip(data['u'], data['v'])])
    data['chi_d'] = np.array([wrap_to_pi(p + b) if math.isfinite(p) else np.nan
                              for p, b in zip(data['psi_d'], data['beta'])])
    if cfg is not None:
        path_core = make_path(cfg.waypoints)
        st = PathState()
        legs, thetas, progress = [], [], []
        for x, y in zip(data['x'], data['y']):
            ref, st = path_core.query(float(x), float(y), st)
            legs.append(ref.leg)
            thetas.append(ref.theta)
            progress.append(ref.progress)
            if ref.complete:
                break
        # The series ends at the state that completed the mission (the sim may have stepped
        # once or twice more before its halt arrived).
        n = len(legs)
        stamps = stamps[:n]
        data = {k: v[:n] for k, v in data.items()}
        data['leg'], data['theta'], data['progress'] = (np.array(legs, float),
                                                        np.array(thetas), np.array(progress))
        vc, bc = cfg.ship.current_speed, math.radians(cfg.ship.current_direction_deg)
        data['u_r'] = data['u'] - vc * np.cos(bc - data['psi'])
        delta_max = cfg.autopilot.delta_max
    else:
        data['leg'] = np.zeros(n)
        delta_max = math.radians(35.0)
    data['saturated'] = (np.abs(data['delta_c']) >= delta_max - 1e-9).astype(float)
    complete = False
    if '/mission_complete' in bag.topics:
        for _, msg in iter_decoded(bag, '/mission_complete'):
            complete = complete or bool(msg.data)
    meta = {'scenario': bag.scenario.get('scenario_name', os.path.basename(path.rstrip('/'))),
            'title': bag.scenario.get('title', ''), 'bag': path,
            'closed_cleanly': closed_cleanly(bag),
            'guidance_law': (cfg.guidance.guidance_law if cfg is not None
                             else bag.scenario.get('guidance_law', ''))}
    ts = TimeSeries(data, complete, float(data['t'][-1]), meta)
    return BagSeries(bag, ts, cfg, stamps)


def replay_guidance(bs: BagSeries) -> dict[str, float]:
    """
    Re-run waypoint manager, guidance and autopilot cores on the recorded /odom.

    The guidance's heading is compared with the recorded /heading_ref (as the ENU yaw the node
    publishes) and the autopilot, fed the recorded heading like the node, with the recorded
    /rudder_cmd. Returns the largest absolute differences [rad] and the samples compared.
    """
    cfg = bs.config
    if cfg is None:
        raise BagError('the bag stores no scenario: cannot replay')
    d = bs.series.data
    path_core = make_path(cfg.waypoints)
    pst = PathState()
    ast = AutopilotState()
    lst = initial_guidance_state()
    t_prev = t_prev_g = None
    worst_h = worst_r = 0.0
    compared = 0
    for i in range(len(bs.series)):
        t, x, y, psi = d['t'][i], d['x'][i], d['y'][i], d['psi'][i]
        ref, pst = path_core.query(float(x), float(y), pst)
        g, lst = guidance(float(x), float(y), float(d['u'][i]), float(d['v'][i]), ref.x_p,
                          ref.y_p, ref.gamma_p, lst, cfg.guidance,
                          0.0 if t_prev_g is None else float(t) - t_prev_g)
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
    return {'heading_ref_max_abs_diff_rad': worst_h, 'rudder_cmd_max_abs_diff_rad': worst_r,
            'samples_compared': compared}
