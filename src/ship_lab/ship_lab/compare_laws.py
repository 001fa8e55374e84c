"""
Every guidance law on every scenario, in-process: a KPI table and overlaid figures.

``ros2 run ship_lab compare_laws [--scenarios ...] [--laws ...] [--set NODE.KEY=VALUE ...]
[--out DIR]`` runs :func:`ship_mission.closed_loop.run_batch` for each (scenario, law) with the law
as an override of the scenario (``vf_guidance.guidance_law``; ``--set`` adds overrides for
every run, e.g. ``ship_sim.model_variant=consistent``), prints the KPI table as Markdown and
writes ``kpi.md``, ``kpi.csv``, ``kpi.json`` and, per scenario, ``<scenario>_trajectory.png``
and ``<scenario>_cte_rudder.png`` (the laws overlaid) into DIR (default
``out/compare-<time>``).

KPIs (:mod:`ship_mission.metrics`): outcome (what ended the run, from its ``reason_kind``:
completed, off path, infeasible, time limit or diverged, with the sim time; the full reason,
with its numbers, under the table and in ``reason``), time to complete,
approach time (first |y_e| <= 1 m), cross-track RMS and max after the approach, heading loops
(full turns of the heading on a leg), mean |rudder rate| and the share of time the rudder
command is saturated. A KPI that does not exist for a run (no completion, no approach) is
written as ``n/a`` (null in JSON, empty in CSV), never as a number, and why is said under the
table (and in kpi.json's ``missing``). Exit status: 0 when every run was computed, 1 when a
run failed, 2 for bad arguments.
"""

import argparse
import csv
import json
import math
import os
import sys
import time
from dataclasses import dataclass, fields
from typing import Any

import yaml

from ship_common.params import ParameterError
from ship_common.scenario import ScenarioError
from ship_mission.closed_loop import run_batch
from ship_mission.metrics import compute_metrics
from ship_mission.suite_config import (load_config, NODE_AUTOPILOT, NODE_GUIDANCE, NODE_MISSION,
                                       NODE_SHIP, NODE_WAYPOINTS, SuiteConfig)
from ship_mission.time_series import TimeSeries
from vf_guidance.guidance import LAW_NAMES

#: Scenarios compared by default.
DEFAULT_SCENARIOS = ('paper_straight', 'paper_curved', 'no_current', 'cross_current',
                     'strong_cross_current', 'hard_start', 'unstable_plant')

#: (metrics key, column title, format) of the table, in order.
KPIS = (
    ('time_to_complete_s', 'time to complete [s]', '%.1f'),
    ('approach_time_s', 'approach [s]', '%.1f'),
    ('cte_rms_after_approach_m', 'y_e RMS after approach [m]', '%.2f'),
    ('cte_max_after_approach_m', 'y_e max after approach [m]', '%.2f'),
    ('heading_loops', 'heading loops', '%d'),
    ('rudder_rate_mean_abs_deg_s', 'mean abs rudder rate [deg/s]', '%.2f'),
    ('rudder_saturated_share', 'rudder saturated [%]', '%.1f'),
)


@dataclass
class Run:
    """One (scenario, law) run: its series, configuration and KPIs (what the figures need)."""

    scenario: str
    law: str
    series: TimeSeries
    config: SuiteConfig
    kpis: dict[str, Any]


def parse_set(items: list[str]) -> dict[str, dict[str, Any]]:
    """
    Parse ``NODE.KEY=VALUE`` overrides (VALUE as YAML) into {node: {key: value}}.

    Only keys the in-process runner reads are accepted (fields of the cores' parameter
    classes, see :class:`ship_mission.suite_config.SuiteConfig`); raises ParameterError otherwise.
    """
    probe = load_config(DEFAULT_SCENARIOS[0])
    known = {NODE_MISSION: probe.mission, NODE_SHIP: probe.ship, NODE_WAYPOINTS: probe.waypoints,
             NODE_GUIDANCE: probe.guidance, NODE_AUTOPILOT: probe.autopilot}
    out: dict[str, dict[str, Any]] = {}
    for item in items:
        lhs, sep, value = item.partition('=')
        node, dot, key = lhs.partition('.')
        if not sep or not dot:
            raise ParameterError(item, 'expected NODE.KEY=VALUE')
        if node not in known or key not in {f.name for f in fields(known[node])}:
            raise ParameterError(lhs, 'not a parameter the in-process runner reads (nodes: %s)'
                                 % ', '.join(known))
        if node == NODE_GUIDANCE and key == 'guidance_law':
            raise ParameterError(lhs, 'use --laws to choose the laws')
        out.setdefault(node, {})[key] = yaml.safe_load(value)
    return out


def run_one(scenario: str, law: str, overrides: dict[str, dict[str, Any]]) -> Run:
    """Run one law on one scenario in-process and compute its KPIs."""
    ov = {k: dict(v) for k, v in overrides.items()}
    ov.setdefault(NODE_GUIDANCE, {})['guidance_law'] = law
    cfg = load_config(scenario, ov)
    ts = run_batch(cfg)
    ts.meta['label'] = law
    m = compute_metrics(ts, delta_max=cfg.autopilot.delta_max)
    kpis = {'scenario': cfg.name, 'law': law, 'outcome': outcome_label(ts),
            'reason_kind': ts.reason_kind, 'reason': ts.reason}
    why = m.get('missing', {})
    for key, _, _ in KPIS:
        v = m.get(key)
        if key == 'rudder_saturated_share' and v is not None:
            v = 100.0 * v
        kpis[key] = v if v is not None and math.isfinite(v) else None
    kpis['missing'] = {key: why.get(key, 'not a finite number')
                       for key, _, _ in KPIS if kpis[key] is None}
    return Run(cfg.name, law, ts, cfg, kpis)


def outcome_label(ts: TimeSeries) -> str:
    """Short outcome of a run for the table: its reason kind and when, e.g. 'infeasible (70 s)'."""
    if ts.complete:
        return 'completed'
    return '%s (%.0f s)' % (ts.reason_kind.replace('_', ' '), ts.end_time)


def reason_notes(runs: list[Run]) -> str:
    """Return one line per run that did not complete: what ended it, in full."""
    return '\n'.join('%s / %s: %s' % (r.scenario, r.law, r.kpis['reason'] or r.kpis['outcome'])
                     for r in runs if r.kpis['reason_kind'] != 'completed')


def _cell(v: Any, fmt: str) -> str:
    return 'n/a' if v is None else fmt % v


def markdown_table(runs: list[Run]) -> str:
    """Return the KPI table as Markdown, one row per (scenario, law)."""
    head = ['scenario', 'law', 'outcome'] + [title for _, title, _ in KPIS]
    lines = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    for r in runs:
        cells = [r.scenario, r.law, r.kpis['outcome']]
        cells += [_cell(r.kpis[key], fmt) for key, _, fmt in KPIS]
        lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def missing_notes(runs: list[Run]) -> str:
    """Return one line per ``n/a`` of the table: which run, which KPI and why."""
    titles = {key: title for key, title, _ in KPIS}
    return '\n'.join('n/a: %s / %s, %s: %s' % (r.scenario, r.law, titles[key], why)
                     for r in runs for key, why in r.kpis['missing'].items())


def write_outputs(runs: list[Run], out_dir: str) -> list[str]:
    """Write kpi.md, kpi.csv, kpi.json and the figures; return the paths written."""
    from ship_lab.plots import draw_comparison
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    p = os.path.join(out_dir, 'kpi.md')
    with open(p, 'w', encoding='utf-8') as f:
        notes = '\n'.join(n for n in (reason_notes(runs), missing_notes(runs)) if n)
        f.write(markdown_table(runs) + '\n' + ('\n' + notes + '\n' if notes else ''))
    paths.append(p)
    cols = (['scenario', 'law', 'outcome', 'reason_kind', 'reason']
            + [key for key, _, _ in KPIS])
    p = os.path.join(out_dir, 'kpi.csv')
    with open(p, 'w', encoding='utf-8', newline='') as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        for r in runs:
            w.writerow({c: ('' if r.kpis[c] is None else r.kpis[c]) for c in cols})
    paths.append(p)
    p = os.path.join(out_dir, 'kpi.json')
    with open(p, 'w', encoding='utf-8') as f:
        json.dump([r.kpis for r in runs], f, indent=2)
    paths.append(p)
    by_scenario: dict[str, list[Run]] = {}
    for r in runs:
        by_scenario.setdefault(r.scenario, []).append(r)
    for name, group in by_scenario.items():
        paths += draw_comparison(group, out_dir, name, group[0].config.mission.title or name)
    return paths


def main(argv: list[str] | None = None) -> int:
    """Command line of ``compare_laws``."""
    ap = argparse.ArgumentParser(prog='compare_laws', description=__doc__.splitlines()[1])
    ap.add_argument('--scenarios', nargs='+', default=list(DEFAULT_SCENARIOS),
                    help='scenario names or YAML paths (default: %(default)s)')
    ap.add_argument('--laws', nargs='+', default=list(LAW_NAMES), choices=LAW_NAMES,
                    help='guidance laws (default: all)')
    ap.add_argument('--set', dest='overrides', action='append', default=[],
                    metavar='NODE.KEY=VALUE', help='override a parameter in every run')
    ap.add_argument('--out', default=None, help='output folder (default: out/compare-<time>)')
    args = ap.parse_args(argv)
    try:
        overrides = parse_set(args.overrides)
        for s in args.scenarios:
            load_config(s, overrides)
    except (ParameterError, ScenarioError) as exc:
        print('compare_laws: %s' % exc, file=sys.stderr)
        return 2
    out = args.out or os.path.join('out', 'compare-%s' % time.strftime('%Y%m%d-%H%M%S'))
    runs: list[Run] = []
    failed = []
    for s in args.scenarios:
        for law in args.laws:
            t0 = time.perf_counter()
            try:
                runs.append(run_one(s, law, overrides))
            except (ArithmeticError, ValueError) as exc:
                failed.append('%s / %s: %s' % (s, law, exc))
                print('compare_laws: %s / %s could not be computed: %s' % (s, law, exc),
                      file=sys.stderr)
                continue
            wall = time.perf_counter() - t0
            print('  %s / %s: %s in %.1f s' % (s, law, runs[-1].kpis['outcome'], wall),
                  file=sys.stderr)
    if not runs:
        print('compare_laws: no run could be computed', file=sys.stderr)
        return 1
    if overrides:
        print('Overrides in every run: %s' % ', '.join(args.overrides))
    print(markdown_table(runs))
    notes = '\n'.join(n for n in (reason_notes(runs), missing_notes(runs)) if n)
    if notes:
        print('\n' + notes)
    try:
        for p in write_outputs(runs, out):
            print('written: %s' % p)
    except OSError as exc:
        print('compare_laws: cannot write output: %s' % exc, file=sys.stderr)
        return 1
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main())
