"""
The plant against free-running model tests: turning circles and zig-zags, measured vs simulated.

``validate_plant FILE... [--plants literal|consistent|mmg ...] [--wind measured|none]
[--thrust-factor F] [--mmg-crossflow-yaw-factor F] [--json OUT] [--out DIR]`` reads
free-running test records in the FRT-DS-ESSO CSV layout (columns ``t [s]``,
``x_position_mid [m]``, ``u_velo [m/s]``, ``y_position_mid [m]``, ``vm_velo [m/s]``,
``psi_hat [rad]``, ``r_angvelo [rad/s]``,
``n_prop [rps]``, ``delta_rudder [rad]``, and for ``--wind measured`` (default none)
``wind_velo_true [m/s]`` and ``wind_dir_true [rad]``, the direction the true wind comes
from; more columns are ignored), Froude-scales each record from the model's length
(``--model-length``, 3.0 m) to the plant's (325 m / ``scale``), finds the manoeuvre in the
rudder signal and drives each plant variant open loop from the measured state at the execute
instant with the measured rudder angle (as the servo's command), shaft speed and, with
``--wind measured``, true wind. Per test it reports:

- turns: advance and tactical diameter [L] (heading change 90 and 180 deg), the steady turning
  rate [deg/s] (mean over 180-720 deg of heading change; the record must reach 270 deg) and the
  speed ratio U_steady / U_execute over the same window;
- zig-zags: the first and second overshoot [deg] and the time to the first reversal [s]; the
  plant's own from a heading-triggered zig-zag with the measured rudder amplitude, the
  measured check heading and the measured shaft speed;
- for the plant also the yaw-rate RMS error [deg/s] over the manoeuvre and the position error
  [m] at 30 and 60 s after the execute instant (open loop, measured inputs).

A value that cannot be computed is null in the JSON with the reason in ``missing`` and ``n/a``
in the table, listed under it; the exit status is then 1. Bad files or arguments: one line on
stderr, exit 2. Sign conventions of the records are the suite's (x north-like, y to its right,
psi and r clockwise, positive rudder turns to starboard).
"""

import argparse
import csv
import json
import math
import os
import sys
import time
from dataclasses import replace
from typing import Any, NamedTuple

import numpy as np

from ship_common import cli
from ship_common.interrupts import interruptible
from ship_common.progress import Progress
from ship_sim.esso_osaka import ShipParams, ShipState
from ship_sim.plants import make_plant

#: The record's columns: CSV header -> field of :class:`Record`.
CSV_COLUMNS = {'t [s]': 't', 'x_position_mid [m]': 'x', 'y_position_mid [m]': 'y',
               'u_velo [m/s]': 'u', 'vm_velo [m/s]': 'v', 'psi_hat [rad]': 'psi',
               'r_angvelo [rad/s]': 'r', 'n_prop [rps]': 'n', 'delta_rudder [rad]': 'delta'}
#: The true wind's columns (read when present; ``--wind measured`` needs them).
WIND_COLUMNS = {'wind_velo_true [m/s]': 'wind_speed', 'wind_dir_true [rad]': 'wind_from'}
WIND_CHOICES = ('measured', 'none')
VARIANTS = ('literal', 'consistent', 'mmg')
MODEL_LENGTH = 3.0          # [m] the FRT-DS-ESSO model
MAX_ROWS = 1_000_000
MIN_ROWS = 20
HOLD_BAND = math.radians(3.0)    # |delta - hold| that counts as holding the rudder
REVERSAL_BAND = math.radians(1.0)  # |delta - hold| beyond which a zig-zag's reversal began
SIDE_SHARE = 0.65     # share of the held angle beyond which the rudder is on a side
HOLD_S = 2.0          # [s] shortest hold
CHAIN_GAP_S = 5.0     # [s] longest time between two holds of a zig-zag
TURN_KEYS = ('advance_L', 'tactical_diameter_L', 'steady_turn_rate_deg_s', 'speed_ratio')
ZIGZAG_KEYS = ('overshoot1_deg', 'overshoot2_deg', 'time_to_first_reversal_s')
ERROR_KEYS = ('r_rms_deg_s', 'position_error_30_m', 'position_error_60_m')


class RecordError(ValueError):
    """A record that cannot be read or has no manoeuvre in it (one line)."""


class Record(NamedTuple):
    """One free-running test: arrays of equal length, SI units, radians."""

    name: str
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    u: np.ndarray
    v: np.ndarray
    psi: np.ndarray
    r: np.ndarray
    n: np.ndarray
    delta: np.ndarray
    #: true wind speed [m/s] and the direction it comes from [rad] (None: not in the file)
    wind_speed: np.ndarray | None = None
    wind_from: np.ndarray | None = None


class Manoeuvre(NamedTuple):
    """Where the manoeuvre is in a record (sample indices) and its rudder."""

    kind: str               #: 'turn' or 'zigzag'
    start: int              #: execute: the rudder starts moving to its first hold
    end: int                #: last sample of the manoeuvre (the rudder still held)
    amplitude: float        #: held rudder angle [rad], signed (turn) or of the first hold
    reversals: tuple[int, ...]   #: zig-zag: first sample of each rudder reversal
    #: zig-zag: the held angles to starboard and to port [rad] (medians of the holds)
    sides: tuple[float, float] = (0.0, 0.0)


def read_record(path: str) -> Record:
    """Read a record in the FRT-DS-ESSO layout; raise :class:`RecordError` (one line)."""
    name = os.path.splitext(os.path.basename(path))[0]
    try:
        with open(path, newline='', encoding='utf-8') as f:
            reader = csv.reader(f)
            header = [h.strip() for h in next(reader, [])]
            missing = [c for c in CSV_COLUMNS if c not in header]
            if missing:
                raise RecordError('%s: no column %s' % (path, ', '.join(missing)))
            idx = [header.index(c) for c in CSV_COLUMNS]
            has_wind = all(c in header for c in WIND_COLUMNS)
            if has_wind:
                idx += [header.index(c) for c in WIND_COLUMNS]
            rows: list[list[float]] = []
            for line_no, row in enumerate(reader, start=2):
                if not any(cell.strip() for cell in row):
                    continue          # empty rows (the files end with some)
                if len(rows) >= MAX_ROWS:
                    raise RecordError('%s: more than %d rows' % (path, MAX_ROWS))
                try:
                    vals = [float(row[i]) for i in idx]
                except (IndexError, ValueError):
                    raise RecordError('%s:%d: a required value is missing or not a number'
                                      % (path, line_no)) from None
                if not all(math.isfinite(v) for v in vals):
                    raise RecordError('%s:%d: a value is NaN or infinite' % (path, line_no))
                rows.append(vals)
    except OSError as exc:
        raise RecordError('%s: %s' % (path, exc.strerror or exc)) from None
    except (UnicodeDecodeError, csv.Error) as exc:
        raise RecordError('%s: not a CSV text file (%s)' % (path, exc)) from None
    if len(rows) < MIN_ROWS:
        raise RecordError('%s: %d rows, at least %d needed' % (path, len(rows), MIN_ROWS))
    a = np.array(rows, dtype=float)
    if not np.all(np.diff(a[:, 0]) > 0.0):
        raise RecordError('%s: time does not increase' % path)
    return Record(name, *(a[:, i] for i in range(a.shape[1])))


def need_wind(rec: Record) -> None:
    """Raise :class:`RecordError` if the record has no true-wind columns."""
    if rec.wind_speed is None or rec.wind_from is None:
        raise RecordError('%s: no column %s (or run with --wind none)'
                          % (rec.name, ', '.join(WIND_COLUMNS)))


def froude_scale(rec: Record, k: float) -> Record:
    """Froude-scale a record by the length ratio k (lengths k, times and speeds sqrt(k))."""
    s = math.sqrt(k)
    return rec._replace(t=rec.t * s, x=rec.x * k, y=rec.y * k, u=rec.u * s, v=rec.v * s,
                        r=rec.r / s, n=rec.n / s,
                        wind_speed=None if rec.wind_speed is None else rec.wind_speed * s)


def _ramp_start(delta: np.ndarray, i: int, toward: float) -> int:
    """Walk back from sample i while the rudder was moving toward ``toward`` [rad]."""
    while i > 0 and abs(delta[i - 1] - toward) > abs(delta[i] - toward) + 1e-6:
        i -= 1
    return i


def find_manoeuvre(rec: Record) -> Manoeuvre:
    """
    Find the turn or zig-zag in the rudder signal; raise :class:`RecordError` if there is none.

    The held angle A is the median of |delta| where |delta| > 5 deg (the holds take most of a
    record; a spike does not move the median). A hold is a run
    of samples, at least HOLD_S long, with delta beyond SIDE_SHARE A on one side (course
    keeping on the approach stays below). Holds of alternating sides that follow each other
    within CHAIN_GAP_S make a chain; a chain of three or more holds is a zig-zag, otherwise the
    longest hold is a turn. The execute instant is the sample before the rudder's ramp into
    the first hold; a zig-zag's reversals start at the first sample after each hold that
    leaves its held angle by more than REVERSAL_BAND.
    """
    d, t = rec.delta, rec.t
    big = np.abs(d)
    if big.max() < math.radians(5.0):
        raise RecordError('%s: the rudder never exceeds 5 deg: no manoeuvre' % rec.name)
    amp = float(np.median(big[big > math.radians(5.0)]))
    side = np.where(d > SIDE_SHARE * amp, 1, np.where(d < -SIDE_SHARE * amp, -1, 0))
    holds: list[list[int]] = []            # [first, last, side] of each run
    for i in range(len(d)):
        if side[i] == 0:
            continue
        if holds and holds[-1][2] == side[i] and holds[-1][1] == i - 1:
            holds[-1][1] = i
        else:
            holds.append([i, i, int(side[i])])
    holds = [h for h in holds if t[h[1]] - t[h[0]] >= HOLD_S]
    if not holds:
        raise RecordError('%s: the rudder is never held for %g s: no manoeuvre'
                          % (rec.name, HOLD_S))
    chains: list[list[list[int]]] = []
    for h in holds:
        last = chains[-1][-1] if chains else None
        if last is not None and last[2] == -h[2] and t[h[0]] - t[last[1]] <= CHAIN_GAP_S:
            chains[-1].append(h)
        else:
            chains.append([h])
    chain = max(chains, key=len)

    def held(h: list[int]) -> float:
        return float(np.median(d[h[0]:h[1] + 1]))
    if len(chain) >= 3:
        first = chain[0]
        start = _ramp_start(d, first[0], held(first))
        reversals = []
        for h in chain[:-1]:
            j, hold = h[1], held(h)
            while j > h[0] and abs(d[j] - hold) > REVERSAL_BAND:
                j -= 1
            reversals.append(j + 1)
        pos = [held(h) for h in chain if h[2] > 0]
        neg = [held(h) for h in chain if h[2] < 0]
        return Manoeuvre('zigzag', start, chain[-1][1], held(first), tuple(reversals),
                         (float(np.median(pos)), float(np.median(neg))))
    h = max(holds, key=lambda h: t[h[1]] - t[h[0]])
    hold = held(h)
    # The hold's end: the last sample within the band before the rudder leaves it for good.
    inside = np.flatnonzero(np.abs(d[h[0]:h[1] + 1] - hold) <= HOLD_BAND)
    return Manoeuvre('turn', _ramp_start(d, h[0], hold), h[0] + int(inside[-1]), hold, ())


# --- metrics (the same functions for the measurement and the plant) ---------------------------
def _cross(t: np.ndarray, h: np.ndarray, level: float) -> float | None:
    """Return the first time where h reaches level (linear interpolation), None if never."""
    i = np.flatnonzero(h >= level)
    if len(i) == 0:
        return None
    k = int(i[0])
    if k == 0:
        return float(t[0])
    f = (level - h[k - 1]) / (h[k] - h[k - 1])
    return float(t[k - 1] + f * (t[k] - t[k - 1]))


def turn_metrics(t: np.ndarray, x: np.ndarray, y: np.ndarray, psi: np.ndarray,
                 u: np.ndarray, v: np.ndarray, r: np.ndarray, sign: float, length: float
                 ) -> tuple[dict[str, float | None], dict[str, str]]:
    """
    Advance, tactical diameter [L], steady rate [deg/s] and speed ratio of a turn from execute.

    :param sign: +1 for a turn to starboard, -1 to port
    :param length: ship length L [m]
    :returns: (values, reasons of the values that are None)
    """
    out: dict[str, float | None] = dict.fromkeys(TURN_KEYS)
    why: dict[str, str] = {}
    h = sign * (np.unwrap(psi) - psi[0])
    c, s = math.cos(psi[0]), math.sin(psi[0])
    along = (x - x[0]) * c + (y - y[0]) * s
    across = -(x - x[0]) * s + (y - y[0]) * c
    for key, level, arr in (('advance_L', math.pi / 2, along),
                            ('tactical_diameter_L', math.pi, across)):
        tc = _cross(t, h, level)
        if tc is None:
            why[key] = 'heading changed only %.0f deg' % math.degrees(h.max())
        else:
            out[key] = abs(float(np.interp(tc, t, arr))) / length
    h_end = float(h.max())
    if h_end < 1.5 * math.pi:
        why['steady_turn_rate_deg_s'] = why['speed_ratio'] = (
            'heading changed only %.0f deg (270 needed for the steady window)'
            % math.degrees(h_end))
    else:
        w = (h >= math.pi) & (h <= 4 * math.pi)
        U = np.hypot(u, v)
        out['steady_turn_rate_deg_s'] = math.degrees(float(np.mean(sign * r[w])))
        out['speed_ratio'] = float(np.mean(U[w]) / U[0]) if U[0] > 0 else None
        if out['speed_ratio'] is None:
            why['speed_ratio'] = 'no speed at the execute instant'
    return out, why


def zigzag_metrics(t: np.ndarray, psi: np.ndarray, reversals: tuple[int, ...], sign: float
                   ) -> tuple[dict[str, float | None], dict[str, str], float | None]:
    """
    First and second overshoot [deg] and time to the first reversal [s] of a zig-zag.

    The check heading psi_c is the heading change at the first reversal; overshoot 1 is the
    largest heading change beyond it until the second reversal, overshoot 2 the largest beyond
    -psi_c from the second reversal on (until the third, or the end if the heading turned back).

    :param reversals: sample indices of the first samples of each rudder reversal
    :param sign: side of the first rudder hold (+1 starboard)
    :returns: (values, reasons of the values that are None, psi_c [rad] or None)
    """
    out: dict[str, float | None] = dict.fromkeys(ZIGZAG_KEYS)
    why: dict[str, str] = {}
    h = sign * (np.unwrap(psi) - psi[0])
    if not reversals:
        for key in ZIGZAG_KEYS:
            why[key] = 'the rudder never reversed'
        return out, why, None
    r1 = reversals[0]
    out['time_to_first_reversal_s'] = float(t[r1] - t[0])
    psi_c = float(h[r1])
    for key, i0, i1, hh in (('overshoot1_deg', r1, reversals[1] if len(reversals) > 1 else None,
                             h),
                            ('overshoot2_deg', reversals[1] if len(reversals) > 1 else None,
                             reversals[2] if len(reversals) > 2 else None, -h)):
        if i0 is None:
            why[key] = 'the rudder reversed only %d time(s)' % len(reversals)
            continue
        seg = hh[i0:(i1 + 1 if i1 is not None else len(hh))]
        k = int(np.argmax(seg))
        if i1 is None and k == len(seg) - 1:
            why[key] = 'the record ends before the heading turned back'
            continue
        out[key] = math.degrees(float(seg[k]) - psi_c)
    return out, why, psi_c


# --- the plants ------------------------------------------------------------------------------
class Run(NamedTuple):
    """A simulated or measured trajectory over the manoeuvre (from the execute instant)."""

    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    psi: np.ndarray
    u: np.ndarray
    v: np.ndarray
    r: np.ndarray
    delta: np.ndarray


def measured_run(rec: Record, m: Manoeuvre) -> Run:
    """Return the record's samples from execute to the manoeuvre's end."""
    s = slice(m.start, m.end + 1)
    return Run(rec.t[s], rec.x[s], rec.y[s], rec.psi[s], rec.u[s], rec.v[s], rec.r[s],
               rec.delta[s])


def simulate(p: ShipParams, rec: Record, m: Manoeuvre, zigzag_check: float | None = None,
             wind: bool = False) -> tuple[Run, tuple[int, ...]]:
    """
    Drive the plant of ``p`` from the measured state at execute over the manoeuvre's samples.

    Open loop with the measured rudder as the command and the measured shaft speed, each held
    over a sample interval; or, with ``zigzag_check`` [rad], a heading-triggered zig-zag of the
    measured held angles (each side's) from the sample after execute on (the command reverses
    when the heading change from execute passes +-check). With ``wind`` the measured true wind
    drives the plant's wind force (:mod:`ship_sim.wind`), held over each sample too.

    :returns: the run and the samples (from execute) at which the zig-zag's command reversed
    """
    i0 = m.start
    U0 = math.hypot(rec.u[i0], rec.v[i0])
    plant = make_plant(p, max(U0, 0.05))
    x = ShipState(float(rec.u[i0]), float(rec.v[i0]), float(rec.r[i0]), float(rec.x[i0]),
                  float(rec.y[i0]), float(rec.psi[i0]), float(rec.delta[i0]))
    cols = [[float(v)] for v in (rec.t[i0], x.x, x.y, x.psi, x.u_r, x.v_r, x.r, x.delta)]
    sign = 1.0 if m.amplitude > 0 else -1.0
    side = sign
    psi0 = x.psi
    switches = []
    for k in range(i0, m.end):
        if zigzag_check is None or k == i0:
            cmd = float(rec.delta[k])
        else:
            # A zig-zag's heading change stays within +-180 deg: no unwrapping needed.
            if side * math.remainder(x.psi - psi0, 2 * math.pi) >= zigzag_check:
                side = -side
                switches.append(k - i0)
            cmd = m.sides[0] if side > 0 else m.sides[1]
        if wind:
            plant.set_wind(float(rec.wind_speed[k]), float(rec.wind_from[k]))
        x = plant.step(x, cmd, float(rec.n[k]), float(rec.t[k + 1] - rec.t[k]))
        for c, val in zip(cols, (rec.t[k + 1], x.x, x.y, x.psi, x.u_r, x.v_r, x.r, x.delta)):
            c.append(float(val))
    return Run(*(np.array(c) for c in cols)), tuple(switches)


def same_window(meas: Run, sim: Run, sign: float) -> dict[str, float | None]:
    """
    Return the plant's mean turning rate [deg/s] and speed ratio over the measured steady window.

    The window is the time span in which the measured heading change is 180-720 deg (as in
    :func:`turn_metrics`, which needs 270 deg); a plant that turns slower than the model, and
    so has no steady window of its own, is compared over the same time (None without a
    measured window).
    """
    keys = ('rate_in_measured_window_deg_s', 'speed_ratio_in_measured_window')
    h = sign * (np.unwrap(meas.psi) - meas.psi[0])
    speed = np.hypot(sim.u, sim.v)
    if float(h.max()) < 1.5 * math.pi or speed[0] <= 0.0:
        return dict.fromkeys(keys)
    w = (h >= math.pi) & (h <= 4.0 * math.pi)
    return {keys[0]: float(np.degrees(sign * np.mean(sim.r[w]))),
            keys[1]: float(np.mean(speed[w]) / speed[0])}


def compare(rec: Record, m: Manoeuvre, variant: str, length: float,
            base: ShipParams, wind: bool = False) -> tuple[dict[str, Any], Run, Run]:
    """Return the result object of one test and variant, the measured and the plant's run."""
    meas = measured_run(rec, m)
    p = replace(base, model_variant=variant)
    sim, _ = simulate(p, rec, m, wind=wind)
    sign = 1.0 if m.amplitude > 0 else -1.0
    missing: dict[str, dict[str, str]] = {'measured': {}, 'plant': {}}
    if m.kind == 'turn':
        mv, mw = turn_metrics(meas.t, meas.x, meas.y, meas.psi, meas.u, meas.v, meas.r, sign,
                              length)
        pv, pw = turn_metrics(sim.t, sim.x, sim.y, sim.psi, sim.u, sim.v, sim.r, sign, length)
        pv.update(same_window(meas, sim, sign))
    else:
        rev = tuple(i - m.start for i in m.reversals)
        mv, mw, psi_c = zigzag_metrics(meas.t, meas.psi, rev, sign)
        if psi_c is None or psi_c <= 0.0:
            pv = dict.fromkeys(ZIGZAG_KEYS)
            pw = {k: 'no measured check heading' for k in ZIGZAG_KEYS}
        else:
            zz, switches = simulate(p, rec, m, zigzag_check=psi_c, wind=wind)
            pv, pw, _ = zigzag_metrics(zz.t, zz.psi, switches, sign)
    missing['measured'].update(mw)
    missing['plant'].update(pw)
    err = np.degrees(sim.r - meas.r)
    pv['r_rms_deg_s'] = float(np.sqrt(np.mean(err * err)))
    for key, at in (('position_error_30_m', 30.0), ('position_error_60_m', 60.0)):
        tt = meas.t - meas.t[0]
        if tt[-1] < at:
            pv[key] = None
            missing['plant'][key] = 'the manoeuvre lasts only %.0f s' % tt[-1]
        else:
            dx = np.interp(at, tt, sim.x - meas.x)
            dy = np.interp(at, tt, sim.y - meas.y)
            pv[key] = float(math.hypot(dx, dy))
    res = {'test': rec.name, 'kind': m.kind, 'variant': variant,
           'rudder_deg': math.degrees(m.amplitude), 'shaft_speed_rps': float(
               np.median(rec.n[m.start:m.end + 1])),
           'duration_s': float(meas.t[-1] - meas.t[0]),
           'measured': mv, 'plant': pv,
           'missing': {k: v for k, v in missing.items() if v}}
    return res, meas, sim


# --- output ---------------------------------------------------------------------------------
def _cell(v: Any, fmt: str = '%.2f') -> str:
    return 'n/a' if v is None else fmt % v


def markdown_table(results: list[dict[str, Any]]) -> str:
    """Render the per-test table as Markdown: the measured values beside each variant's."""
    turns = [r for r in results if r['kind'] == 'turn']
    zigs = [r for r in results if r['kind'] == 'zigzag']
    lines = []
    if turns:
        lines += ['| test | rudder [deg] | n [rps] | variant | advance [L] | tactical diam. [L] '
                  '| steady r [deg/s] | speed ratio | r RMS err [deg/s] | pos. err 30 s [m] '
                  '| pos. err 60 s [m] |', '|' + '---|' * 11]
        lines += _rows(turns, TURN_KEYS)
        lines.append('')
    if zigs:
        lines += ['| test | rudder [deg] | n [rps] | variant | overshoot 1 [deg] '
                  '| overshoot 2 [deg] | first reversal [s] | r RMS err [deg/s] '
                  '| pos. err 30 s [m] | pos. err 60 s [m] |', '|' + '---|' * 10]
        lines += _rows(zigs, ZIGZAG_KEYS)
    return '\n'.join(lines)


def _rows(results: list[dict[str, Any]], keys: tuple[str, ...]) -> list[str]:
    lines = []
    seen = set()
    for r in results:
        head = '| %s | %+.0f | %.2f |' % (r['test'], r['rudder_deg'], r['shaft_speed_rps'])
        if r['test'] not in seen:
            seen.add(r['test'])
            cells = ' | '.join(_cell(r['measured'][k]) for k in keys)
            lines.append(head + ' measured | ' + cells + ' | | | |')
        lines.append(head + ' %s | ' % r['variant']
                     + ' | '.join(_cell(r['plant'].get(k)) for k in keys + ERROR_KEYS) + ' |')
    return lines


def missing_notes(results: list[dict[str, Any]]) -> list[str]:
    """One line per value that could not be computed."""
    out = []
    done = set()
    for r in results:
        for who, reasons in r['missing'].items():
            for key, why in reasons.items():
                tag = (r['test'], who if who == 'measured' else r['variant'], key)
                if tag in done:
                    continue
                done.add(tag)
                out.append('%s, %s, %s: n/a (%s)' % (tag + (why,)))
    return out


def draw(name: str, meas: Run, sims: dict[str, Run], length: float, out_dir: str) -> str:
    """One figure per test: trajectory [L] and yaw rate, measured and each variant."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.8))
    for label, run, style in [('measured', meas, 'k-')] + [
            (v, s, c) for (v, s), c in zip(sims.items(), ('C0--', 'C1-.', 'C3-'))]:
        ax.plot((run.y - meas.y[0]) / length, (run.x - meas.x[0]) / length, style, label=label)
        bx.plot(run.t - meas.t[0], np.degrees(run.r), style, label=label)
    ax.set_xlabel('y [L]')
    ax.set_ylabel('x [L]')
    ax.set_aspect('equal', adjustable='datalim')
    ax.legend()
    ax.set_title(name)
    bx.set_xlabel('time from execute [s] (plant scale)')
    bx.set_ylabel('yaw rate r [deg/s]')
    bx.grid(True)
    fig.tight_layout()
    path = os.path.join(out_dir, '%s.png' % name)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def validate(paths: list[str], variants: list[str], model_length: float = MODEL_LENGTH,
             base: ShipParams | None = None, out_dir: str | None = None, wind: str = 'none',
             progress: Progress | None = None) -> list[dict[str, Any]]:
    """
    Read, scale and compare every record; raise RecordError on the first bad one.

    :param progress: advanced by each (record, variant) simulated

    :param wind: ``measured`` drives the plants with each record's true wind, ``none`` without
        a wind force
    """
    base = base or ShipParams()
    length = 325.0 / base.scale
    k = length / model_length
    recs = []
    for path in paths:
        rec = froude_scale(read_record(path), k)
        recs.append((rec, find_manoeuvre(rec)))
        if wind == 'measured':
            need_wind(rec)
    results = []
    for rec, m in recs:
        sims = {}
        meas = None
        for variant in variants:
            res, meas, sims[variant] = compare(rec, m, variant, length, base,
                                               wind=wind == 'measured')
            res['wind'] = wind
            results.append(res)
            if progress is not None:
                progress.advance(what='%s, %s' % (rec.name, variant))
        if out_dir is not None and meas is not None:
            draw(rec.name, meas, sims, length, out_dir)
    return results


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``validate_plant``."""
    ap = argparse.ArgumentParser(prog='validate_plant', description=__doc__.splitlines()[1])
    ap.add_argument('files', nargs='+', metavar='FILE', help='free-running test records (CSV)')
    cli.add_plants(ap, VARIANTS, aliases=('--variant',))
    ap.add_argument('--model-length', type=float, default=MODEL_LENGTH, metavar='M',
                    help='length of the tested model [m] (default: %(default)s)')
    ap.add_argument('--wind', choices=WIND_CHOICES, default='none',
                    help='none: no wind force (default: the wind coefficients are a generic '
                    'loaded tanker, and with them the MMG plant fits the zig-zags worse, '
                    'docs/plant_validation.md); measured: the true wind of each record drives '
                    'the wind force of the plant (ship_sim.wind)')
    ap.add_argument('--thrust-factor', type=float, default=1.0, metavar='F',
                    help='thrust_factor of the Abkowitz variants (default: %(default)s, the '
                    'source table; 0.39 balances the straight runs)')
    ap.add_argument('--mmg-crossflow-yaw-factor', type=float, default=1.0, metavar='F',
                    help='mmg_crossflow_yaw_factor of the MMG variant (default: %(default)s, '
                    'as published; 0.4 fits the speed loss in 35-deg turns)')
    cli.add_json(ap, 'the per-test results')
    cli.add_out(ap, 'the figures and validation.md', default_text='none written')
    cli.add_quiet(ap, 'progress on stderr')
    return ap


@interruptible('validate_plant')
def main(argv: list[str] | None = None) -> int:
    """Command line of ``validate_plant``."""
    args = build_parser().parse_args(argv)
    if not (math.isfinite(args.model_length) and 0.1 <= args.model_length <= 400.0):
        print('validate_plant: --model-length must be in 0.1-400 m', file=sys.stderr)
        return 2
    if args.out:
        try:
            os.makedirs(args.out, exist_ok=True)
        except OSError as exc:
            print('validate_plant: cannot create %s: %s' % (args.out, exc), file=sys.stderr)
            return 2
    try:
        base = ShipParams(thrust_factor=args.thrust_factor,
                          mmg_crossflow_yaw_factor=args.mmg_crossflow_yaw_factor)
    except ValueError as exc:
        print('validate_plant: --thrust-factor or --mmg-crossflow-yaw-factor: %s' % exc,
              file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    variants = list(dict.fromkeys(args.plants))
    bar = Progress('validate_plant', len(args.files) * len(variants), unit='simulations',
                   enabled=not args.quiet)
    try:
        results = validate(args.files, variants, args.model_length,
                           base=base, out_dir=args.out, wind=args.wind, progress=bar)
    except RecordError as exc:
        print('validate_plant: %s' % exc, file=sys.stderr)
        return 2
    finally:
        bar.close()
    text = markdown_table(results)
    notes = missing_notes(results)
    print(text)
    if notes:
        print('\n' + '\n'.join(notes))
    print('\n%d test(s), %d variant(s) in %.1f s'
          % (len({r['test'] for r in results}), len(set(args.plants)),
             time.perf_counter() - t0), file=sys.stderr)
    try:
        if args.json:
            with open(args.json, 'w', encoding='utf-8') as f:
                json.dump(results, f, indent=2)
        if args.out:
            with open(os.path.join(args.out, 'validation.md'), 'w', encoding='utf-8') as f:
                f.write(text + ('\n\n' + '\n'.join(notes) if notes else '') + '\n')
    except OSError as exc:
        print('validate_plant: cannot write output: %s' % exc, file=sys.stderr)
        return 1
    return 1 if notes else 0


if __name__ == '__main__':
    sys.exit(main())
