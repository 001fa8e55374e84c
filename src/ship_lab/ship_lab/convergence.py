"""
The paper's exponential bound, measured: |y_e(t)| <= k |y_e0| exp(-lambda t) on a straight line.

``ros2 run ship_lab convergence [--laws ...] [--errors 1 5 20 50 100] [--out DIR]`` runs
each law in-process (:func:`ship_mission.closed_loop.run_batch`) on a 5 km straight line without
current (the ``no_current`` scenario's ship, autopilot and plant), the ship starting
``y_e0`` to starboard of the line, heading along it, at 0.41 m/s. It prints per case and per
ball the envelope fit defined below, checks the Property of theta (Definition and Property
before eq. 32; :func:`vf_guidance.guidance.check_theta`) on the law's parameters, writes
``convergence.md`` / ``convergence.json`` and draws ``convergence_<law>.png`` (|y_e| on a log
scale with the envelopes) into DIR (default ``out/convergence-<time>``), with ``report.html``:
one self-contained page of what was run, the Property check, the tables, every case that
could not be fitted or did not complete (with its reason) and the figures embedded. Progress
per run on stderr (``--quiet``: none).

The fit (e(t) = |y_e(t)|, e0 = e(0)):

* window: [0, T_w], T_w the time after which e stays below ``floor`` e0 (0.1 %) until the
  end of the run; the numerical noise floor below it is left out. A case that never settles
  within the floor cannot be fitted: the tool says so and exits 1.
* lambda_k (k = 1, 2): the LARGEST rate for which e(t) <= k e0 exp(-lambda t) holds on the
  whole window, lambda_k = min over 0 < t <= T_w of ln(k e0 / e(t)) / t; none when e(t) > k e0
  somewhere (k = 1 is the form of the paper's eq. 42, which needs eq. 37, e(t) <= e0).
* per ball r (semiglobal): lambda_k(r) = min of lambda_k over the cases with e0 <= r.
* the paper's rate c(r) of eq. (40), U C_r / sqrt(Delta^(2 theta(r)) + r^(2 theta(r))) with
  C_r of eq. (33) on [0, r] and U the desired speed; the nominal rate c*(r) = min over
  0 < |y| <= r of Phi(y) = U sin(alpha(y)) / |y| (eq. 38 for the vector field, alpha the
  law's approach angle gamma_p - chi_d), the rate of the nominal system (34) with psi~ = 0;
  and for each, the SMALLEST k with which the measured e(t) obeys that rate on the window.
  c(r) and c*(r) exist for the laws without state (vector_field, los, nelson).
"""

import argparse
import json
import math
import os
import sys
import time
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ship_common import cli
from ship_common.interrupts import interruptible
from ship_common.params import ParameterError, spec_of
from ship_common.progress import Progress
from ship_common.scenario import ScenarioError
from ship_lab import report
from ship_mission.closed_loop import run_batch
from ship_mission.metrics import jsonable
from ship_mission.suite_config import (load_config, NODE_GUIDANCE, NODE_MISSION, NODE_SHIP,
                                       NODE_WAYPOINTS)
from ship_mission.time_series import TimeSeries
from ship_sim.esso_osaka import ShipParams
from vf_guidance.guidance import (check_theta, GuidanceParams, initial_guidance_state,
                                  law_function, LAW_NAMES, LawInputs)

ERRORS = (1.0, 5.0, 20.0, 50.0, 100.0)   #: initial cross-track errors [m]
FLOOR = 1e-3                              #: window ends when e stays below FLOOR e0
LINE_LENGTH = 5000.0                      #: [m]
STATELESS = ('vector_field', 'los', 'nelson')


@dataclass
class Case:
    """One run from one initial error, and its fit."""

    law: str
    e0: float
    t: np.ndarray
    e: np.ndarray
    t_w: float | None          #: end of the window [s] (None: never settled)
    max_ratio: float           #: max e / e0 (eq. 37 wants <= 1)
    lam: dict[int, float | None]   #: k -> largest lambda [1/s]


def case_config(law: str, e0: float, base: str = 'no_current', variant: str | None = None,
                ship_name: str | None = None) -> Any:
    """
    Return the configuration of one case; ParameterError when ``e0`` [m] cannot be run.

    The time limit grows with e0 (600 s + 8 s/m), so a very large e0 is refused by the
    mission's own range of ``time_limit``.

    :param variant: plant model variant (None: the base scenario's)
    :param ship_name: ship file (None: the base scenario's ship)
    """
    ship: dict[str, Any] = {'x0': 0.0, 'y0': float(e0), 'psi0_deg': 0.0, 'current_speed': 0.0}
    if ship_name:
        ship['ship'] = ship_name
    if variant:
        ship['model_variant'] = variant
    return load_config(base, {
        NODE_WAYPOINTS: {'waypoints_ned': [0.0, 0.0, LINE_LENGTH, 0.0],
                         'path_type': 'straight'},
        NODE_SHIP: ship,
        NODE_MISSION: {'time_limit': 600.0 + 8.0 * e0},
        NODE_GUIDANCE: {'guidance_law': law}})


def run_case(law: str, e0: float, base: str = 'no_current', variant: str | None = None,
             ship_name: str | None = None) -> TimeSeries:
    """Run ``law`` from ``e0`` m to starboard of a straight northbound line, no current."""
    return run_batch(case_config(law, e0, base, variant, ship_name))


def largest_rate(t: np.ndarray, e: np.ndarray, e0: float, k: float) -> float | None:
    """Largest lambda with e(t) <= k e0 exp(-lambda t) on the samples (t > 0); None if none."""
    if np.any(e > k * e0):
        return None
    m = t > 0.0
    return float(np.min(np.log(k * e0 / np.maximum(e[m], 1e-300)) / t[m]))


def smallest_k(t: np.ndarray, e: np.ndarray, e0: float, lam: float) -> float:
    """Smallest k with e(t) <= k e0 exp(-lam t) on the samples."""
    return float(np.max(e / e0 * np.exp(lam * t)))


def fit_case(law: str, ts: TimeSeries) -> Case:
    """Fit the envelope of one run (see the module docstring)."""
    t, e = np.asarray(ts['t']), np.abs(np.asarray(ts['y_e']))
    e0 = float(e[0])
    above = np.flatnonzero(e > FLOOR * e0)
    t_w = None
    if len(above) and above[-1] + 1 < len(t):
        t_w = float(t[above[-1] + 1])
    lam: dict[int, float | None] = {}
    if t_w is not None:
        w = t <= t_w
        for k in (1, 2):
            lam[k] = largest_rate(t[w], e[w], e0, float(k))
    return Case(law, e0, t, e, t_w, float(np.max(e) / e0), lam)


def approach_angle(law: str, y: np.ndarray, params: GuidanceParams) -> np.ndarray:
    """alpha(y) = gamma_p - chi_d [rad] of a stateless law on a northbound line (no crab)."""
    p = replace(params, guidance_law=law, crab_source='none')
    res = law_function(law)(LawInputs(y, 0.0 * y, 0.0 * y, initial_guidance_state(len(y)), p,
                                      0.0))
    return -np.asarray(res.chi_d)


def nominal_rate(law: str, r: float, u: float, params: GuidanceParams) -> float:
    """c*(r) = min over 0 < y <= r of U sin(alpha(y)) / y [1/s] (the nominal system's rate)."""
    y = np.linspace(r / 4000.0, r, 4000)
    return float(np.min(u * np.sin(approach_angle(law, y, params)) / y))


def paper_rate(r: float, u: float, params: GuidanceParams, law: str) -> float | None:
    """c(r) of eq. (40) for the vector field (theta = 1 for los); None for other laws."""
    if law == 'vector_field':
        theta = params.theta()
    elif law == 'los':
        def theta(y: float) -> float:
            return 1.0
    else:
        return None
    c_r = check_theta(theta, y_max=r)
    th = theta(r)
    # sqrt(D^(2 th) + r^(2 th)) in logs: th ln(max) + 0.5 ln(1 + (min/max)^(2 th))
    a, b = max(params.delta, r), min(params.delta, r)
    log_den = th * math.log(a) + 0.5 * math.log1p((b / a) ** (2.0 * th))
    return u * c_r * math.exp(-log_den) if c_r > 0.0 else 0.0


def property_check(law: str, params: GuidanceParams, r: float) -> str:
    """Describe the Property of theta (Definition before eq. 32 and eq. 33) for this law."""
    if law == 'los':
        return 'theta = 1 (eq. 13 with theta = 1): Property holds, C_r = 1'
    if law != 'vector_field':
        return 'no theta: the Property does not apply'
    try:
        c_r = check_theta(params.theta(), y_max=r)
    except ParameterError as exc:
        return 'Property FAILS: %s' % exc.reason
    desc = 'theta = %g + %g |y_e|: theta(0) >= 1 and non-decreasing (eq. 32) hold' % (
        params.theta_0, params.theta_gain)
    if c_r > 0.0:
        return desc + '; C_r = %.4f on |y_e| <= %g m (eq. 33): Property holds' % (c_r, r)
    return desc + '; C_r = 0 (theta(0) > 1): eq. 33 gives no exponential rate'


def _fmt(v: Any, f: str = '%.4f') -> str:
    return 'none' if v is None else f % v


def analyse(laws: list[str], errors: list[float], variant: str | None = None,
            ship_name: str | None = None, progress: Progress | None = None
            ) -> tuple[list[dict], list[dict], list[str], dict[str, list[Case]]]:
    """
    Run and fit every case; return (case rows, ball rows, property lines, cases by law).

    Each case row also holds what ended its run (``reason_kind``, ``reason``).
    """
    base = load_config('no_current')
    params, u = base.guidance, base.ship.desired_speed
    case_rows, ball_rows, props = [], [], []
    cases: dict[str, list[Case]] = {}
    for law in laws:
        props.append('%s: %s' % (law, property_check(law, params, max(errors))))
        cases[law] = []
        for e0 in errors:
            ts = run_case(law, e0, variant=variant, ship_name=ship_name)
            c = fit_case(law, ts)
            cases[law].append(c)
            row = {'law': law, 'y_e0_m': e0, 'window_end_s': c.t_w,
                   'max_ratio': c.max_ratio, 'lambda_k1': c.lam.get(1),
                   'lambda_k2': c.lam.get(2), 'reason_kind': ts.reason_kind,
                   'reason': ts.reason}
            if progress is not None:
                progress.advance(what='%s from %g m: %s' % (law, e0, ts.reason_kind))
            if law in STATELESS and c.t_w is not None:
                w = c.t <= c.t_w
                cs = nominal_rate(law, e0, u, params)
                row.update({'c_star': cs, 'k_for_c_star': smallest_k(c.t[w], c.e[w], e0, cs)})
                cp = paper_rate(e0, u, params, law)
                if cp is not None:
                    row.update({'c_paper': cp,
                                'k_for_c_paper': smallest_k(c.t[w], c.e[w], e0, cp)})
            case_rows.append(row)
        for r in errors:
            inside = [row for row in case_rows if row['law'] == law and row['y_e0_m'] <= r]
            ball: dict[str, Any] = {'law': law, 'r_m': r}
            for k in (1, 2):
                vals = [row['lambda_k%d' % k] for row in inside]
                ball['lambda_k%d' % k] = (None if any(v is None for v in vals)
                                          else min(vals))
            ball_rows.append(ball)
    return case_rows, ball_rows, props, cases


def tables(case_rows: list[dict], ball_rows: list[dict], props: list[str]) -> str:
    """Render the results as Markdown."""
    out = ['Property of theta (eqs. 32-33):', ''] + ['- ' + p for p in props] + ['']
    out += ['| law | y_e0 [m] | window [s] | max e/e0 (eq. 37) | lambda, k=1 [1/s] | '
            'lambda, k=2 [1/s] | c(r) eq. 40 [1/s] | k for c(r) | c*(r) nominal [1/s] | '
            'k for c*(r) |', '|' + '---|' * 10]
    for r in case_rows:
        out.append('| %s | %g | %s | %.4f | %s | %s | %s | %s | %s | %s |' % (
            r['law'], r['y_e0_m'], _fmt(r['window_end_s'], '%.1f'), r['max_ratio'],
            _fmt(r['lambda_k1'], '%.5f'), _fmt(r['lambda_k2']),
            _fmt(r.get('c_paper'), '%.3g'), _fmt(r.get('k_for_c_paper'), '%.3f'),
            _fmt(r.get('c_star')), _fmt(r.get('k_for_c_star'), '%.2f')))
    out += ['', '| law | ball r [m] | lambda(r), k=1 [1/s] | lambda(r), k=2 [1/s] |',
            '|---|---|---|---|']
    for b in ball_rows:
        out.append('| %s | %g | %s | %s |' % (b['law'], b['r_m'], _fmt(b['lambda_k1'], '%.5f'),
                                              _fmt(b['lambda_k2'])))
    return '\n'.join(out)


def draw(cases: dict[str, list[Case]], out_dir: str) -> list[str]:
    """Draw |y_e(t)| (log scale) and the k = 2 envelopes, one figure per law."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from ship_lab.plots import COLORS
    paths = []
    for law, group in cases.items():
        fig, ax = plt.subplots(figsize=(8.0, 5.0))
        for i, c in enumerate(group):
            col = COLORS[i % len(COLORS)]
            ax.semilogy(c.t, np.maximum(c.e, 1e-6), '-', color=col, lw=1.4,
                        label='|y_e0| = %g m' % c.e0)
            lam = c.lam.get(2)
            if lam is not None and c.t_w is not None:
                tt = c.t[c.t <= c.t_w]
                ax.semilogy(tt, 2.0 * c.e0 * np.exp(-lam * tt), '--', color=col, lw=1.0,
                            label='2 |y_e0| exp(-%.4f t)' % lam)
        ax.set_xlabel('time [s]')
        ax.set_ylabel('|y_e| [m]')
        ax.set_ylim(1e-4, 300.0)
        ax.grid(True, which='both', alpha=0.3)
        ax.legend(fontsize=7, ncol=2)
        ax.set_title('Convergence from a straight-line offset, no current: %s' % law)
        p = os.path.join(out_dir, 'convergence_%s.png' % law)
        fig.tight_layout()
        fig.savefig(p, dpi=110)
        plt.close(fig)
        paths.append(p)
    return paths


def html_report(info: list, text: str, case_rows: list[dict], figures: list[str]) -> str:
    """Return the study's page: what was run, the tables, the cases not fitted, the figures."""
    # A case's run ends at its time limit by design (the line is long): not a failure.
    bad = [r for r in case_rows if r['window_end_s'] is None
           or r['reason_kind'] not in ('completed', 'time_limit')]
    return report.page('convergence: the exponential bound, measured', info, [
        report.section('Property of theta and the fitted rates', report.markdown(text)),
        report.section(
            'Outcomes: runs per reason kind',
            report.table(['reason kind', 'runs'], [
                [k, sum(1 for r in case_rows if r['reason_kind'] == k)]
                for k in dict.fromkeys(r['reason_kind'] for r in case_rows)])),
        report.section(
            'Cases not fitted, or ended before their time limit (%d of %d)'
            % (len(bad), len(case_rows)),
            report.table(['law', 'y_e0 [m]', 'reason kind', 'reason', 'fit'], [
                [r['law'], '%g' % r['y_e0_m'], r['reason_kind'], r['reason'],
                 'no envelope: never stayed within %g %% of y_e0' % (100.0 * FLOOR)
                 if r['window_end_s'] is None else 'fitted'] for r in bad])
            if bad else report.paragraph('Every case was fitted; each run ran to its time limit '
                                         '(600 s + 8 s per m of y_e0) or completed.')),
        report.section('Figures', *(report.figure(p) for p in figures))])


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``convergence``."""
    ap = argparse.ArgumentParser(prog='convergence', description=__doc__.splitlines()[1])
    cli.add_laws(ap, spec_of(GuidanceParams, 'guidance_law').choices, default=LAW_NAMES)
    ap.add_argument('--errors', nargs='+', type=float, default=list(ERRORS), metavar='M',
                    help='initial cross-track errors [m] (default: %s)'
                    % ' '.join('%g' % e for e in ERRORS))
    cli.add_plant(ap, spec_of(ShipParams, 'model_variant').choices,
                  default_text="the no_current scenario's", aliases=('--variant',))
    cli.add_ship(ap, 'every case')
    cli.add_out(ap, 'convergence.md, convergence.json, the figures and report.html',
                default_text='out/convergence-<time>')
    cli.add_quiet(ap, 'progress on stderr')
    return ap


@interruptible('convergence')
def main(argv: list[str] | None = None) -> int:
    """Command line of ``convergence``."""
    args = build_parser().parse_args(argv)
    argv = sys.argv[1:] if argv is None else argv
    if not all(math.isfinite(e) and e > 0.0 for e in args.errors):
        print('convergence: --errors must be finite and > 0', file=sys.stderr)
        return 2
    errors = sorted(args.errors)
    try:
        for law in args.laws:
            for e0 in errors:
                case_config(law, e0, variant=args.plant, ship_name=args.ship)
    except (ParameterError, ScenarioError) as exc:
        print('convergence: --errors %g cannot be run: %s' % (e0, exc), file=sys.stderr)
        return 2
    out = args.out or os.path.join('out', 'convergence-%s' % time.strftime('%Y%m%d-%H%M%S'))
    t0 = time.perf_counter()
    bar = Progress('convergence', len(args.laws) * len(errors), enabled=not args.quiet)
    case_rows, ball_rows, props, cases = analyse(args.laws, errors, args.plant, args.ship, bar)
    bar.close()
    text = tables(case_rows, ball_rows, props)
    print(text)
    unfit = [r for r in case_rows if r['window_end_s'] is None]
    for r in unfit:
        print('convergence: %s from %g m never stayed within %g %% of y_e0: no envelope fitted'
              % (r['law'], r['y_e0_m'], 100.0 * FLOOR), file=sys.stderr)
    try:
        os.makedirs(out, exist_ok=True)
        with open(os.path.join(out, 'convergence.md'), 'w', encoding='utf-8') as f:
            f.write(text + '\n')
        with open(os.path.join(out, 'convergence.json'), 'w', encoding='utf-8') as f:
            json.dump(jsonable({'cases': case_rows, 'balls': ball_rows, 'property': props,
                                'floor': FLOOR}), f, indent=2)
        figures = draw(cases, out)
        for p in figures:
            print('written: %s' % p)
        print('written: %s' % os.path.join(out, 'convergence.md'))
        info = report.run_info(
            'convergence', argv, laws=', '.join(args.laws),
            initial_errors='%s m' % ', '.join('%g' % e for e in errors),
            base_scenario='no_current (a %g m straight line, no current)' % LINE_LENGTH,
            plant_variant=args.plant or load_config('no_current').ship.model_variant,
            runs=len(case_rows), wall_time='%.1f s' % (time.perf_counter() - t0))
        print('written: %s' % report.write(out, html_report(info, text, case_rows, figures)))
    except OSError as exc:
        print('convergence: cannot write output: %s' % exc, file=sys.stderr)
        return 1
    return 1 if unfit else 0


if __name__ == '__main__':
    sys.exit(main())
