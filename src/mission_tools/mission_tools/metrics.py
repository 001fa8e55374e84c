"""
Path-following metrics of one mission's time series (pure; numpy only).

Input: a mapping of column name to array with at least ``t, y_e, psi, psi_d, delta, leg``;
optional ``u, v, u_r, beta, delta_c, chi_d``. Output: a flat dict of floats (JSON-ready; NaN
where a metric is undefined, e.g. settling that never happened). Missing samples (NaN, e.g. a
topic that ended one step early in a bag) are left out of each metric.

Definitions (README, Metrics):

* first approach: ends at the first sample with |y_e| <= ``approach_band`` [m];
* settling after a switch: time from a leg change until |y_e| stays within ``settle_band`` [m]
  until the next change (NaN if it never does);
* saturation share: share of samples with |delta| >= delta_max - 1e-9 rad
  (``ship_common.limits.SATURATION_TOLERANCE_RAD``);
* heading error: wrap(psi - psi_d), psi_d the guidance's heading (eq. 43);
* heading loops: full 360 deg turns on one leg (waypoint_manager.mission_check, the counter the
  waypoint manager reports on /diagnostics), in all and per leg;
* guidance_law: the law that ran (from the series' ``meta``), when known.
"""

import math
from typing import Any, Mapping

import numpy as np

from ship_common.angles import wrap_to_pi
from ship_common.limits import RUDDER_STOP_RAD, SATURATION_TOLERANCE_RAD
from vf_guidance.guidance import crab_angle
from waypoint_manager.mission_check import heading_loops_per_leg

APPROACH_BAND = 1.0  # [m]
SETTLE_BAND = 1.0    # [m]


def _rms(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    return float(np.sqrt(np.mean(a * a))) if len(a) else float('nan')


def _max_abs(a: np.ndarray) -> float:
    a = a[np.isfinite(a)]
    return float(np.max(np.abs(a))) if len(a) else float('nan')


def compute_metrics(ts: Mapping | object, delta_max: float = RUDDER_STOP_RAD,
                    approach_band: float = APPROACH_BAND,
                    settle_band: float = SETTLE_BAND) -> dict:
    """Compute the metrics of one time series (see module docstring)."""
    data = ts.data if hasattr(ts, 'data') else ts
    complete = bool(getattr(ts, 'complete', data.get('complete', False)))
    t = np.asarray(data['t'], dtype=float)
    y_e = np.asarray(data['y_e'], dtype=float)
    leg = np.asarray(data['leg'], dtype=float)
    m: dict = {'complete': complete, 'samples': int(len(t)),
               'duration_s': float(t[-1] - t[0]) if len(t) else 0.0}
    m['time_to_complete_s'] = float(t[-1] - t[0]) if complete and len(t) else float('nan')
    m['cte_rms_m'] = _rms(y_e)
    m['cte_max_m'] = _max_abs(y_e)
    inside = np.flatnonzero(np.abs(y_e) <= approach_band)
    i0 = int(inside[0]) if len(inside) else len(t)
    m['approach_time_s'] = float(t[i0] - t[0]) if i0 < len(t) else float('nan')
    m['cte_rms_after_approach_m'] = _rms(y_e[i0:])
    m['cte_max_after_approach_m'] = _max_abs(y_e[i0:])
    legs = np.unique(leg)
    m['cte_rms_per_leg_m'] = {str(int(k)): _rms(y_e[leg == k]) for k in legs}
    m['cte_max_per_leg_m'] = {str(int(k)): _max_abs(y_e[leg == k]) for k in legs}
    switches = np.flatnonzero(np.diff(leg) != 0) + 1
    settle = {}
    bounds = list(switches) + [len(t)]
    for a, b in zip(switches, bounds[1:]):
        outside = np.flatnonzero(np.abs(y_e[a:b]) > settle_band)
        if not len(outside):
            settle[str(int(leg[a]))] = 0.0
        elif outside[-1] + 1 < b - a:
            settle[str(int(leg[a]))] = float(t[a + outside[-1] + 1] - t[a])
        else:
            settle[str(int(leg[a]))] = float('nan')
    m['settling_after_switch_s'] = settle
    if 'psi' in data:
        loops = heading_loops_per_leg(data['psi'], leg)
        m['heading_loops'] = int(sum(loops.values()))
        m['heading_loops_per_leg'] = loops
    law = (getattr(ts, 'meta', None) or {}).get('guidance_law')
    if law:
        m['guidance_law'] = str(law)
    if 'psi_d' in data and 'psi' in data:
        m['heading_error_rms_deg'] = math.degrees(
            _rms(wrap_to_pi(np.asarray(data['psi'], float) - np.asarray(data['psi_d'], float))))
    delta = np.asarray(data['delta'], dtype=float)
    m['rudder_mean_abs_deg'] = (math.degrees(float(np.nanmean(np.abs(delta))))
                                if np.isfinite(delta).any() else float('nan'))
    if len(t) > 1:
        rate = np.diff(delta) / np.maximum(np.diff(t), 1e-12)
        m['rudder_rate_mean_abs_deg_s'] = (math.degrees(float(np.nanmean(np.abs(rate))))
                                           if np.isfinite(rate).any() else float('nan'))
    else:
        m['rudder_rate_mean_abs_deg_s'] = 0.0
    sat_src = np.asarray(data.get('delta_c', delta), dtype=float)
    m['rudder_saturated_share'] = (float(np.mean(np.abs(sat_src)
                                                 >= delta_max - SATURATION_TOLERANCE_RAD))
                                   if len(t) else 0.0)
    if 'u' in data and 'v' in data:
        u = np.asarray(data['u'], float)
        v = np.asarray(data['v'], float)
        sog = np.hypot(u, v)
        m['speed_over_ground_mean_m_s'] = float(np.mean(sog))
        beta = crab_angle(u, v)   # eq. (10), the guidance's own
        m['crab_angle_mean_abs_deg'] = math.degrees(float(np.mean(np.abs(beta))))
        m['crab_angle_max_abs_deg'] = math.degrees(_max_abs(beta))
    if 'u_r' in data:
        ur = np.asarray(data['u_r'], float)
        m['surge_through_water_mean_m_s'] = float(np.mean(ur))
        m['surge_through_water_std_m_s'] = float(np.std(ur))
    return m


def jsonable(v: Any) -> Any:
    """Return ``v`` with NaN and inf replaced by None (JSON null), through dicts and lists."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: jsonable(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [jsonable(x) for x in v]
    return v


#: The time-series columns each metric needs besides t and the odometry (x, y, psi, u, v).
METRIC_INPUTS = {
    'complete': ('complete',), 'time_to_complete_s': ('complete',),
    'cte_rms_m': ('y_e',), 'cte_max_m': ('y_e',), 'approach_time_s': ('y_e',),
    'cte_rms_after_approach_m': ('y_e',), 'cte_max_after_approach_m': ('y_e',),
    'cte_rms_per_leg_m': ('y_e', 'leg'), 'cte_max_per_leg_m': ('y_e', 'leg'),
    'settling_after_switch_s': ('y_e', 'leg'), 'heading_error_rms_deg': ('psi_d',),
    'heading_loops': ('leg',), 'heading_loops_per_leg': ('leg',),
    'rudder_mean_abs_deg': ('delta',), 'rudder_rate_mean_abs_deg_s': ('delta',),
    'rudder_saturated_share': ('delta_c',),
    'surge_through_water_mean_m_s': ('u_r',), 'surge_through_water_std_m_s': ('u_r',),
}


def mark_missing(m: dict, missing: Mapping[str, str]) -> dict:
    """
    Move the metrics whose inputs are missing out of ``m`` into ``m['missing']``.

    ``missing`` maps a column (or ``complete``) to what it needs (a topic, the scenario);
    each metric that needs it is listed as ``'needs ' + that``. Returns a new dict.
    """
    out = dict(m)
    gone = {}
    for name, cols in METRIC_INPUTS.items():
        lack = [missing[c] for c in cols if c in missing]
        if lack and name in out:
            del out[name]
            gone[name] = 'needs ' + '; needs '.join(dict.fromkeys(lack))
    if gone:
        out['missing'] = gone
    return out


def format_metrics(m: dict) -> str:
    """Render metrics as aligned ``name: value unit`` lines for people (missing ones last)."""
    lines = []
    for key in sorted(m):
        val = m[key]
        if key == 'missing':
            continue
        if isinstance(val, dict):
            items = sorted(val.items(), key=lambda kv: int(kv[0]))
            inner = ', '.join('%s: %.3g' % (k, v) for k, v in items)
            lines.append('  %-32s {%s}' % (key, inner))
        elif isinstance(val, float):
            lines.append('  %-32s %.4g' % (key, val))
        else:
            lines.append('  %-32s %s' % (key, val))
    for key, why in sorted(m.get('missing', {}).items()):
        lines.append('  %-32s missing: %s' % (key, why))
    return '\n'.join(lines)
