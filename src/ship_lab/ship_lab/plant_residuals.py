"""
The MMG plant's equations at the measured states: what the model's forces leave unbalanced.

``plant_residuals FILE... [--mmg-crossflow-yaw-factor F] [--model-length M] [--json OUT]``
reads free-running test records as :mod:`ship_lab.validate_plant` does (the same Froude
scaling and manoeuvre), evaluates the MMG plant's forces (:meth:`MmgEssoOsaka.forces`, with
the inertial terms on the right-hand side) at every measured state (u, v, r, delta, n) of the
manoeuvre and subtracts the measured mass times acceleration::

    e_X = [X - (m + m_x) u_dot] / (rho/2 L d U^2)
    [e_Y, e_N L] = ([Y, N] - M_vr [v_dot, r_dot]) / (rho/2 L d U^2)

(M_vr the plant's sway-yaw mass matrix; the accelerations are the time derivatives of the
measured u, v, r after a centred moving average over ``SMOOTH_S``). A perfect model leaves
zero. Per test it prints the RMS of e_Y and e_N over the manoeuvre (without the smoothing's
edges) and, for turns, the means of e_X, e_Y, e_N over the steady window of
:func:`ship_lab.validate_plant.turn_metrics` (heading change 180-720 deg), with e_Y and e_N
signed so that positive is toward the turn's side, and the measured drift v/U and
r' = r L / U there. A value that cannot be computed (no steady window) is ``n/a`` with the
reason under the table and exit status 1; a bad file or argument is one line and exit 2.
"""

import argparse
import json
import math
import sys
from dataclasses import replace
from typing import Any

import numpy as np

from ship_common.frames import rudder_to_sname
from ship_common import cli
from ship_common.interrupts import interruptible
from ship_lab.validate_plant import (find_manoeuvre, froude_scale, MODEL_LENGTH, read_record,
                                     RecordError)
from ship_sim.esso_osaka import ShipParams, U_EPS
from ship_sim.mmg import MmgEssoOsaka
from ship_sim.plants import make_plant

SMOOTH_S = 2.0      # [s] width of the moving average before differentiating
KEYS = ('rms_e_y', 'rms_e_n', 'steady_e_x', 'steady_e_y', 'steady_e_n', 'steady_drift',
        'steady_r_prime')


def smooth(a: np.ndarray, width: int) -> np.ndarray:
    """Centred moving average over ``width`` samples (odd; the edges average fewer)."""
    ker = np.ones(width)
    return np.convolve(a, ker, mode='same') / np.convolve(np.ones_like(a), ker, mode='same')


def residuals(plant: MmgEssoOsaka, t: np.ndarray, u: np.ndarray, v: np.ndarray,
              r: np.ndarray, delta: np.ndarray, n: np.ndarray, width: int
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Return e_X, e_Y, e_N (module docstring) at every sample; delta in the suite's sign."""
    X, Y, N = plant.forces(u, v, r, rudder_to_sname(delta), n)
    ud, vd, rd = (np.gradient(smooth(a, width), t) for a in (u, v, r))
    i11, i12, i21, i22 = plant.inv
    det = i11 * i22 - i12 * i21            # M_vr is the inverse of inv
    m11, m12, m21, m22 = i22 / det, -i12 / det, -i21 / det, i11 / det
    q = plant.q_f * np.maximum(u * u + v * v, U_EPS * U_EPS)
    e_x = (X - plant.m11 * ud) / q
    e_y = (Y - (m11 * vd + m12 * rd)) / q
    e_n = (N - (m21 * vd + m22 * rd)) / (q * plant.L)
    return e_x, e_y, e_n


def analyse(path: str, base: ShipParams, model_length: float = MODEL_LENGTH
            ) -> dict[str, Any]:
    """Return the result object of one record (``values``, ``missing`` reasons)."""
    p = replace(base, model_variant='mmg')
    plant = make_plant(p, 0.41)
    rec = froude_scale(read_record(path), plant.L / model_length)
    m = find_manoeuvre(rec)
    s = slice(m.start, m.end + 1)
    t, u, v, r = rec.t[s], rec.u[s], rec.v[s], rec.r[s]
    dt = float(np.median(np.diff(t)))
    width = max(2 * int(round(SMOOTH_S / dt / 2.0)) + 1, 3)
    e_x, e_y, e_n = residuals(plant, t, u, v, r, rec.delta[s], rec.n[s], width)
    inner = slice(width, len(t) - width)
    vals: dict[str, float | None] = dict.fromkeys(KEYS)
    missing: dict[str, str] = {}
    if len(t) <= 2 * width + 1:
        for key in KEYS:
            missing[key] = 'the manoeuvre is shorter than twice the smoothing'
    else:
        vals['rms_e_y'] = float(np.sqrt(np.mean(e_y[inner] ** 2)))
        vals['rms_e_n'] = float(np.sqrt(np.mean(e_n[inner] ** 2)))
    sign = 1.0 if m.amplitude > 0 else -1.0
    if m.kind == 'turn':
        h = sign * (np.unwrap(rec.psi[s]) - rec.psi[m.start])
        w = (h >= math.pi) & (h <= 4.0 * math.pi)
        if float(h.max()) < 1.5 * math.pi:
            for key in KEYS[2:]:
                missing[key] = ('heading changed only %.0f deg (270 needed for the steady '
                                'window)' % math.degrees(float(h.max())))
        else:
            U = np.hypot(u[w], v[w])
            vals['steady_e_x'] = float(np.mean(e_x[w]))
            vals['steady_e_y'] = float(np.mean(sign * e_y[w]))
            vals['steady_e_n'] = float(np.mean(sign * e_n[w]))
            vals['steady_drift'] = float(np.mean(sign * v[w] / U))
            vals['steady_r_prime'] = float(np.mean(sign * r[w] * plant.L / U))
    else:
        for key in KEYS[2:]:
            missing[key] = 'not a turn'
    return {'test': rec.name, 'kind': m.kind, 'rudder_deg': math.degrees(m.amplitude),
            'mmg_crossflow_yaw_factor': p.mmg_crossflow_yaw_factor, 'values': vals,
            'missing': missing}


def table(results: list[dict[str, Any]]) -> str:
    """Markdown table of the results."""
    head = ('| test | rudder [deg] | RMS e_Y | RMS e_N | steady e_X | steady e_Y | steady e_N '
            "| steady v/U | steady r' |")
    lines = [head, '|' + '---|' * 9]
    for res in results:
        cells = ['n/a' if res['values'][k] is None else '%.3f' % res['values'][k]
                 for k in KEYS]
        lines.append('| %s | %+.0f | %s |' % (res['test'], res['rudder_deg'], ' | '.join(cells)))
    return '\n'.join(lines)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``plant_residuals``."""
    ap = argparse.ArgumentParser(prog='plant_residuals', description=__doc__.splitlines()[1])
    ap.add_argument('files', nargs='+', metavar='FILE', help='free-running test records (CSV)')
    ap.add_argument('--mmg-crossflow-yaw-factor', type=float, default=1.0, metavar='F',
                    help='mmg_crossflow_yaw_factor (default: %(default)s, as published)')
    ap.add_argument('--model-length', type=float, default=MODEL_LENGTH, metavar='M',
                    help='length of the tested model [m] (default: %(default)s)')
    cli.add_json(ap, 'the per-test results')
    return ap


@interruptible('plant_residuals')
def main(argv: list[str] | None = None) -> int:
    """Command line of ``plant_residuals``."""
    args = build_parser().parse_args(argv)
    if not (math.isfinite(args.model_length) and 0.1 <= args.model_length <= 400.0):
        print('plant_residuals: --model-length must be in 0.1-400 m', file=sys.stderr)
        return 2
    try:
        base = ShipParams(mmg_crossflow_yaw_factor=args.mmg_crossflow_yaw_factor)
    except ValueError as exc:
        print('plant_residuals: --mmg-crossflow-yaw-factor: %s' % exc, file=sys.stderr)
        return 2
    try:
        results = [analyse(path, base, args.model_length) for path in args.files]
    except RecordError as exc:
        print('plant_residuals: %s' % exc, file=sys.stderr)
        return 2
    print(table(results))
    notes = ['%s, %s: n/a (%s)' % (res['test'], key, why)
             for res in results for key, why in res['missing'].items() if why != 'not a turn']
    if notes:
        print('\n' + '\n'.join(notes))
    if args.json:
        try:
            with open(args.json, 'w', encoding='utf-8') as f:
                json.dump(results, f, indent=2)
        except OSError as exc:
            print('plant_residuals: cannot write %s: %s' % (args.json, exc), file=sys.stderr)
            return 1
    return 1 if notes else 0


if __name__ == '__main__':
    sys.exit(main())
