"""
Path-following metrics of one mission's time series (pure; numpy only).

Input: a mapping of column name to array with at least ``t, y_e, psi, psi_d, delta, leg``; optional
``u, v, u_r, beta, delta_c, chi_d``, and ``y_e_true``: where it is given, the cross-track metrics
are those of the true track (y_e is then the measured one). Output: a flat dict of numbers
(JSON-ready). Missing samples (NaN, e.g. a topic that ended one step early in a bag) are left out
of each metric. A metric that cannot be computed (too few samples, no finite sample, a mission that
did not complete, settling that never happened) is never given a number: it is left out and listed
in ``m['missing']`` (name -> why), the one list :func:`mark_missing` adds the metrics of missing
inputs to and :func:`format_metrics` prints. An entry of a per-leg dict that cannot be computed is
listed as ``name.leg``.

Definitions (docs/metrics.md):

* first approach: ends at the first sample with |y_e| <= ``approach_band`` [m];
* settling after a switch: time from a leg change until |y_e| stays within ``settle_band`` [m]
  until the next change (missing if it never does);
* rudder rate: the mean |d delta / dt| over consecutive finite samples with dt > 0;
* rudder reversals per minute: changes of the rudder's direction of motion by more than
  0.1 deg from its last extreme (:func:`rudder_reversals`), per minute of the run;
* saturation share: share of the finite samples with |delta| >= delta_max - 1e-9 rad
  (``ship_common.limits.SATURATION_TOLERANCE_RAD``);
* heading error: wrap(psi - psi_d), psi_d the guidance's heading (eq. 43);
* heading loops: full 360 deg turns on one leg (waypoint_manager.mission_check, the counter the
  waypoint manager reports on /diagnostics), in all and per leg;
* guidance_law: the law that ran (from the series' ``meta``), when known.
"""

import math
from typing import Any, Mapping, Sequence

import numpy as np

from ship_common.angles import wrap_to_pi
from ship_common.limits import RUDDER_STOP_RAD, SATURATION_TOLERANCE_RAD
from vf_guidance.guidance import crab_angle
from waypoint_manager.mission_check import heading_loops_per_leg

APPROACH_BAND = 1.0  # [m]
SETTLE_BAND = 1.0    # [m]


def needs_samples(k: int, have: int) -> str:
    """Return the reason of a metric that needs ``k`` samples and has ``have``."""
    return 'needs at least %d sample%s (have %d)' % (k, '' if k == 1 else 's', have)


def _finite(a: np.ndarray) -> np.ndarray:
    return a[np.isfinite(a)]


def _no_finite(what: str, n: int) -> str:
    return needs_samples(1, 0) if n == 0 else 'no finite %s sample (of %d)' % (what, n)


class _Metrics(dict):
    """The metrics dict: each metric is a number, or an entry of ``missing`` with why."""

    def put(self, key: str, value: Any, why: str = '') -> None:
        """Set ``key`` to ``value``, or, when ``value`` is None, list it as missing ``why``."""
        if value is None:
            self.setdefault('missing', {})[key] = why
        else:
            self[key] = value

    def mean_of(self, key: str, a: np.ndarray, what: str, n: int, fn=np.mean,
                scale: float = 1.0) -> None:
        """Put ``fn`` of the finite samples of ``a`` (times ``scale``), or why there is none."""
        f = _finite(np.asarray(a, dtype=float))
        self.put(key, float(fn(f)) * scale if len(f) else None, _no_finite(what, n))


def _rms(a: np.ndarray) -> float:
    return float(np.sqrt(np.mean(a * a)))


def _max_abs(a: np.ndarray) -> float:
    return float(np.max(np.abs(a)))


def _per_leg(m: _Metrics, key: str, y_e: np.ndarray, leg: np.ndarray, legs: np.ndarray,
             fn) -> None:
    out = {}
    for k in legs:
        on = y_e[(leg == k) & np.isfinite(y_e)]
        if len(on):
            out[str(int(k))] = fn(on)
        else:
            m.put('%s.%d' % (key, int(k)), None,
                  _no_finite('y_e', int(np.count_nonzero(leg == k))))
    m.put(key, out)


def compute_metrics(ts: Mapping | object, delta_max: float = RUDDER_STOP_RAD,
                    approach_band: float = APPROACH_BAND,
                    settle_band: float = SETTLE_BAND) -> dict:
    """Compute the metrics of one time series (see module docstring)."""
    data = ts.data if hasattr(ts, 'data') else ts
    complete = bool(getattr(ts, 'complete', data.get('complete', False)))
    t = np.asarray(data['t'], dtype=float)
    y_e = np.asarray(data['y_e'], dtype=float)
    if 'y_e_true' in data:      # the true track, not the measured one (ship_sim.sensors)
        y_e = np.asarray(data['y_e_true'], dtype=float)
    leg = np.asarray(data['leg'], dtype=float)
    n = len(t)
    m = _Metrics(complete=complete, samples=int(n))
    m.put('duration_s', float(t[-1] - t[0]) if n else None, needs_samples(1, 0))
    if not complete:
        reason = getattr(ts, 'reason', '')
        m.put('time_to_complete_s', None,
              'the mission did not complete' + (' (%s)' % reason if reason else ''))
    else:
        m.put('time_to_complete_s', float(t[-1] - t[0]) if n else None, needs_samples(1, 0))
    ok = np.isfinite(y_e)
    m.mean_of('cte_rms_m', y_e, 'y_e', n, _rms)
    m.mean_of('cte_max_m', y_e, 'y_e', n, _max_abs)
    inside = np.flatnonzero(np.abs(y_e) <= approach_band)
    never = ('never within %g m of the path' % approach_band if ok.any()
             else _no_finite('y_e', n))
    if len(inside):
        i0 = int(inside[0])
        m.put('approach_time_s', float(t[i0] - t[0]))
        after = _finite(y_e[i0:])
        m.put('cte_rms_after_approach_m', _rms(after))
        m.put('cte_max_after_approach_m', _max_abs(after))
    else:
        for key in ('approach_time_s', 'cte_rms_after_approach_m', 'cte_max_after_approach_m'):
            m.put(key, None, never)
    if n:
        legs = np.unique(leg[np.isfinite(leg)])
        _per_leg(m, 'cte_rms_per_leg_m', y_e, leg, legs, _rms)
        _per_leg(m, 'cte_max_per_leg_m', y_e, leg, legs, _max_abs)
    else:
        for key in ('cte_rms_per_leg_m', 'cte_max_per_leg_m'):
            m.put(key, None, needs_samples(1, 0))
    switches = np.flatnonzero(np.diff(leg) != 0) + 1
    settle = {}
    bounds = list(switches) + [n]
    for a, b in zip(switches, bounds[1:]):
        name = str(int(leg[a]))
        outside = np.flatnonzero(np.abs(y_e[a:b]) > settle_band)
        if not len(outside):
            settle[name] = 0.0
        elif outside[-1] + 1 < b - a:
            settle[name] = float(t[a + outside[-1] + 1] - t[a])
        else:
            m.put('settling_after_switch_s.' + name, None, 'still outside %g m at %s'
                  % (settle_band, 'the next switch' if b < n else 'the end of the series'))
    m.put('settling_after_switch_s', settle if n else None, needs_samples(1, 0))
    if 'psi' in data:
        if n:
            loops = heading_loops_per_leg(data['psi'], leg)
            m.put('heading_loops', int(sum(loops.values())))
            m.put('heading_loops_per_leg', loops)
        else:
            for key in ('heading_loops', 'heading_loops_per_leg'):
                m.put(key, None, needs_samples(1, 0))
    law = (getattr(ts, 'meta', None) or {}).get('guidance_law')
    if law:
        m['guidance_law'] = str(law)
    if 'psi_d' in data and 'psi' in data:
        err = wrap_to_pi(np.asarray(data['psi'], float) - np.asarray(data['psi_d'], float))
        m.mean_of('heading_error_rms_deg', err, 'psi - psi_d', n, _rms, math.degrees(1.0))
    delta = np.asarray(data['delta'], dtype=float)
    m.mean_of('rudder_mean_abs_deg', np.abs(delta), 'rudder angle', n,
              scale=math.degrees(1.0))
    if n < 2:
        m.put('rudder_rate_mean_abs_deg_s', None, needs_samples(2, n))
    else:
        dt = np.diff(t)
        with np.errstate(divide='ignore', invalid='ignore'):
            rate = np.where(dt > 0.0, np.diff(delta) / np.where(dt > 0.0, dt, 1.0), np.nan)
        f = _finite(rate)
        m.put('rudder_rate_mean_abs_deg_s',
              math.degrees(float(np.mean(np.abs(f)))) if len(f) else None,
              'no two consecutive finite rudder samples with dt > 0 (of %d)' % n)
    f = _finite(delta)
    m.put('rudder_reversals_per_min',
          60.0 * rudder_reversals(turning_points(f)) / float(t[-1] - t[0])
          if n > 1 and t[-1] > t[0]
          and len(f) > 1 else None, needs_samples(2, len(f)))
    sat_src = _finite(np.asarray(data.get('delta_c', delta), dtype=float))
    m.put('rudder_saturated_share',
          float(np.mean(np.abs(sat_src) >= delta_max - SATURATION_TOLERANCE_RAD))
          if len(sat_src) else None,
          _no_finite('rudder command' if 'delta_c' in data else 'rudder angle', n))
    if 'u' in data and 'v' in data:
        u = np.asarray(data['u'], float)
        v = np.asarray(data['v'], float)
        m.mean_of('speed_over_ground_mean_m_s', np.hypot(u, v), 'velocity', n)
        beta = np.abs(crab_angle(u, v))   # eq. (10), the guidance's own
        m.mean_of('crab_angle_mean_abs_deg', beta, 'velocity', n, scale=math.degrees(1.0))
        m.mean_of('crab_angle_max_abs_deg', beta, 'velocity', n, np.max, math.degrees(1.0))
    if 'u_r' in data:
        ur = np.asarray(data['u_r'], float)
        m.mean_of('surge_through_water_mean_m_s', ur, 'u_r', n)
        f = _finite(ur)     # the spread of one sample is no measurement
        m.put('surge_through_water_std_m_s', float(np.std(f)) if len(f) > 1 else None,
              needs_samples(2, len(f)))
    return dict(m)


def scalar_metrics(ts: Mapping | object, delta_max: float = RUDDER_STOP_RAD,
                   approach_band: float = APPROACH_BAND,
                   settle_band: float = SETTLE_BAND) -> dict:
    """Return :func:`compute_metrics` without its per-leg dicts (their ``missing`` stays)."""
    m = compute_metrics(ts, delta_max, approach_band, settle_band)
    return {k: v for k, v in m.items() if k == 'missing' or not isinstance(v, dict)}


def scalar_metrics_batch(series: Sequence[Any], delta_max: float = RUDDER_STOP_RAD,
                         approach_band: float = APPROACH_BAND,
                         settle_band: float = SETTLE_BAND,
                         loops: list[int | None] | None = None) -> list[dict]:
    """
    :func:`scalar_metrics` of many series (a campaign chunk's), and their heading loops.

    :param loops: filled with each run's heading loops (a list, one entry a run), if given
    :returns: one dict a series
    """
    out = [scalar_metrics(ts, delta_max, approach_band, settle_band) for ts in series]
    if loops is not None:
        loops[:] = [m.get('heading_loops') for m in out]
    return out


#: A rudder reversal counts once the rudder has come back this far from its last extreme
#: [rad] (0.1 deg: below it, a change of direction is noise, not steering-gear wear).
REVERSAL_BAND_RAD = math.radians(0.1)


def rudder_reversals(delta: np.ndarray, band: float = REVERSAL_BAND_RAD) -> int:
    """
    Count the reversals of the rudder's direction of motion, with hysteresis ``band`` [rad].

    The rudder's last extreme is followed; a reversal is counted when the rudder has moved
    more than ``band`` back from it (the extreme then restarts there). A ramp with steps
    smaller than ``band`` back and forth counts nothing.
    """
    count = 0
    direction = 0             # +1 rising, -1 falling, 0 not yet moved by more than band
    values = np.asarray(delta, dtype=float).tolist()    # floats: the cheapest loop
    ext = values[0] if values else 0.0
    for d in values[1:]:
        if direction == 0:
            if abs(d - ext) > band:
                direction, ext = (1 if d > ext else -1), d
        elif direction > 0:
            if d > ext:
                ext = d                                 # further the same way
            elif ext - d > band:
                count += 1
                direction, ext = -1, d
        elif d < ext:
            ext = d
        elif d - ext > band:
            count += 1
            direction, ext = 1, d
    return count


def turning_points(delta: np.ndarray) -> np.ndarray:
    """
    Return the samples of a finite series where its direction of motion changes, and its ends.

    :func:`rudder_reversals` counts the same on them: inside a strictly monotone stretch
    only its end can move the last extreme or cause the one reversal the stretch may hold,
    and a repeated value changes nothing (tested).
    """
    x = np.asarray(delta, dtype=float)
    if len(x) < 3:
        return x
    s = np.sign(np.diff(x))
    keep = np.concatenate(([True], s[:-1] != s[1:], [True]))
    return x[keep]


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
    'rudder_saturated_share': ('delta_c',), 'rudder_reversals_per_min': ('delta',),
    'surge_through_water_mean_m_s': ('u_r',), 'surge_through_water_std_m_s': ('u_r',),
}


#: The metrics that are one number (or a bool) when they can be computed, in the order of
#: :func:`compute_metrics`; the others are per-leg dicts, and ``guidance_law`` a name.
SCALAR_METRICS = (
    'complete', 'samples', 'duration_s', 'time_to_complete_s', 'cte_rms_m', 'cte_max_m',
    'approach_time_s', 'cte_rms_after_approach_m', 'cte_max_after_approach_m', 'heading_loops',
    'heading_error_rms_deg', 'rudder_mean_abs_deg', 'rudder_rate_mean_abs_deg_s',
    'rudder_reversals_per_min', 'rudder_saturated_share', 'speed_over_ground_mean_m_s',
    'crab_angle_mean_abs_deg', 'crab_angle_max_abs_deg', 'surge_through_water_mean_m_s',
    'surge_through_water_std_m_s',
)


def mark_missing(m: dict, missing: Mapping[str, str]) -> dict:
    """
    Move the metrics whose inputs are missing out of ``m`` into ``m['missing']``.

    ``missing`` maps a column (or ``complete``) to what it needs (a topic, the scenario);
    each metric that needs it is listed as ``'needs ' + that``, in place of a number or of
    the reason it could not be computed (the missing input is the first cause). Returns a new
    dict.
    """
    out = dict(m)
    gone = dict(m.get('missing', {}))
    for name, cols in METRIC_INPUTS.items():
        lack = [missing[c] for c in cols if c in missing]
        if lack and (name in out or name in gone):
            out.pop(name, None)
            for key in [k for k in gone if k.startswith(name + '.')]:
                del gone[key]      # the per-leg entries of a metric missing as a whole
            gone[name] = 'needs ' + '; needs '.join(dict.fromkeys(lack))
    out.pop('missing', None)
    if gone:
        out['missing'] = gone
    return out


def _number(v: Any, fmt: str) -> str:
    return fmt % v if isinstance(v, float) else str(v)


def format_metrics(m: dict) -> str:
    """
    Render metrics as aligned ``name: value unit`` lines for people (missing ones last).

    A metric that is missing is printed with why (``missing: needs /rudder_angle``), never as
    a number; a missing entry of a per-leg dict shows as ``n/a`` in the dict and has its own
    ``name.leg  missing: why`` line.
    """
    lines = []
    missing = m.get('missing', {})
    for key in sorted(m):
        val = m[key]
        if key == 'missing':
            continue
        if isinstance(val, dict):
            sub = {k.split('.', 1)[1]: 'n/a' for k in missing if k.startswith(key + '.')}
            items = sorted({**{k: _number(v, '%.3g') for k, v in val.items()}, **sub}.items(),
                           key=lambda kv: int(kv[0]))
            inner = ', '.join('%s: %s' % kv for kv in items)
            lines.append('  %-32s {%s}' % (key, inner))
        else:
            lines.append('  %-32s %s' % (key, _number(val, '%.4g')))
    for key, why in sorted(missing.items()):
        lines.append('  %-32s missing: %s' % (key, why))
    return '\n'.join(lines)
