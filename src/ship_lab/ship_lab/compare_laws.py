"""
Every guidance law on every scenario, in-process: a KPI table and overlaid figures.

``ros2 run ship_lab compare_laws [--scenarios ...] [--laws ...] [--set NODE.KEY=VALUE ...]
[--plant literal|consistent|mmg] [--out DIR]`` runs :func:`ship_mission.closed_loop.run_batch`
for each (scenario, law) with the law as an override of the scenario
(``vf_guidance.guidance_law``; ``--set`` adds overrides for every run, e.g.
``ship_sim.model_variant=consistent``, which ``--plant consistent`` is short for), prints the
KPI table as Markdown and writes ``kpi.md``, ``kpi.csv``, ``kpi.json`` and, per scenario,
``<scenario>_trajectory.png`` and ``<scenario>_cte_rudder.png`` (the laws overlaid) into DIR
(default ``out/compare-<time>``), and ``report.html``: all of it on one self-contained page
(what was run, the tables, the outcome counts, every run that did not complete with its
reason, the figures embedded). Progress per run on stderr (``--quiet``: none).

``--seeds N`` runs every law on N seeds of each scenario whose seed changes anything (sensor
noise, GNSS losses, waves: :attr:`ship_sim.sensors.SensorParams.random`,
:attr:`ship_sim.waves.WaveParams.random`); a scenario without randomness gets one run per law
and a notice on stderr (N copies would be the same run). Seeds mode writes ``seeds.md`` and
``seeds.json`` (each KPI's mean with its 95 % interval, the paired tests) and, per seeded
scenario, ``<scenario>_seeds.png`` (each KPI per law, one dot a seed, with its mean and
interval).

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
from typing import Any, Iterator

import yaml

from ship_common import cli
from ship_common.interrupts import interruptible
from ship_common.params import ParameterError, spec_of
from ship_common.progress import Progress
from ship_common.scenario import ScenarioError
from ship_lab import report
from ship_lab.seed_stats import Interval, interval, LEVEL, pairwise
from ship_mission.closed_loop import run_batch
from ship_mission.metrics import compute_metrics
from ship_mission.suite_config import (load_config, NODE_AUTOPILOT, NODE_GUIDANCE, NODE_MISSION,
                                       NODE_SHIP, NODE_WAYPOINTS, SuiteConfig)
from ship_mission.time_series import REASON_KINDS, TimeSeries
from ship_sim.esso_osaka import ShipParams
from ship_sim.sensors import MAX_SEED
from vf_guidance.guidance import GuidanceParams, LAW_NAMES

#: The plant variants ``--plant`` accepts.
PLANT_VARIANTS = spec_of(ShipParams, 'model_variant').choices
#: Most seeds of one comparison (--seeds).
MAX_SEEDS = 1000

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
    ('rudder_reversals_per_min', 'rudder reversals [1/min]', '%.1f'),
    ('rudder_saturated_share', 'rudder saturated [%]', '%.1f'),
)


@dataclass
class Run:
    """One (scenario, law) run: its series, configuration and KPIs (what the figures need)."""

    scenario: str
    law: str
    series: TimeSeries | None    #: None when only the KPIs were kept (``--seeds``)
    config: SuiteConfig
    kpis: dict[str, Any]
    seeded: bool = False         #: one of the seeds of ``--seeds``


def parse_set(items: list[str]) -> dict[str, dict[str, Any]]:
    """
    Parse ``NODE.KEY=VALUE`` overrides (VALUE as YAML) into {node: {key: value}}.

    Only keys the in-process runner reads are accepted (fields of the cores' parameter
    classes, see :class:`ship_mission.suite_config.SuiteConfig`); raises ParameterError otherwise.
    """
    probe = load_config(DEFAULT_SCENARIOS[0])
    known = {node: {f.name for p in params for f in fields(p)} for node, params in (
        (NODE_MISSION, (probe.mission,)),
        (NODE_SHIP, (probe.ship, probe.sensors, probe.waves)),
        (NODE_WAYPOINTS, (probe.waypoints,)), (NODE_GUIDANCE, (probe.guidance,)),
        (NODE_AUTOPILOT, (probe.autopilot,)))}
    out: dict[str, dict[str, Any]] = {}
    for item in items:
        lhs, sep, value = item.partition('=')
        node, dot, key = lhs.partition('.')
        if not sep or not dot:
            raise ParameterError(item, 'expected NODE.KEY=VALUE')
        if node not in known or key not in known[node]:
            raise ParameterError(lhs, 'not a parameter the in-process runner reads (nodes: %s)'
                                 % ', '.join(known))
        if node == NODE_GUIDANCE and key == 'guidance_law':
            raise ParameterError(lhs, 'use --laws to choose the laws')
        if node == NODE_SHIP and key == 'seed':
            raise ParameterError(lhs, 'use --seeds N (and --first-seed) to choose the seeds')
        try:
            parsed = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            why = getattr(exc, 'problem', None) or str(exc).splitlines()[0]
            raise ParameterError(lhs, 'value %r is not YAML (%s)' % (value, why)) from None
        out.setdefault(node, {})[key] = parsed
    return out


def run_one(scenario: str, law: str, overrides: dict[str, dict[str, Any]],
            seed: int | None = None) -> Run:
    """Run one law on one scenario in-process (with ``seed``: that seed) and its KPIs."""
    ov = {k: dict(v) for k, v in overrides.items()}
    ov.setdefault(NODE_GUIDANCE, {})['guidance_law'] = law
    if seed is not None:
        ov.setdefault(NODE_SHIP, {})['seed'] = seed
    cfg = load_config(scenario, ov)
    ts = run_batch(cfg)
    ts.meta['label'] = law
    m = compute_metrics(ts, delta_max=cfg.autopilot.delta_max)
    kpis = {'scenario': cfg.name, 'law': law, 'seed': cfg.sensors.seed,
            'outcome': outcome_label(ts), 'reason_kind': ts.reason_kind, 'reason': ts.reason}
    why = m.get('missing', {})
    for key, _, _ in KPIS:
        v = m.get(key)
        if key == 'rudder_saturated_share' and v is not None:
            v = 100.0 * v
        kpis[key] = v if v is not None and math.isfinite(v) else None
    kpis['missing'] = {key: why.get(key, 'not a finite number')
                       for key, _, _ in KPIS if kpis[key] is None}
    return Run(cfg.name, law, ts, cfg, kpis)


def has_randomness(cfg: SuiteConfig) -> bool:
    """Return whether the seed changes a run of ``cfg`` (sensor noise, GNSS losses, waves)."""
    return cfg.sensors.random or cfg.waves.random


def outcome_label(ts: TimeSeries) -> str:
    """Short outcome of a run for the table: its reason kind and when, e.g. 'infeasible (70 s)'."""
    if ts.complete:
        return 'completed'
    return '%s (%.0f s)' % (ts.reason_kind.replace('_', ' '), ts.end_time)


def _what(r: Run) -> str:
    return '%s / %s%s' % (r.scenario, r.law, ' / seed %s' % r.kpis['seed'] if r.seeded else '')


def reason_notes(runs: list[Run]) -> str:
    """Return one line per run that did not complete: what ended it, in full."""
    return '\n'.join('%s: %s' % (_what(r), r.kpis['reason'] or r.kpis['outcome'])
                     for r in runs if r.kpis['reason_kind'] != 'completed')


def _job(job: tuple[str, str, int | None], overrides: dict[str, dict[str, Any]]
         ) -> tuple[Run | None, str, float]:
    """Run one (scenario, law, seed); return (run or None, why not, wall time [s])."""
    t0 = time.perf_counter()
    try:
        run = run_one(*job[:2], overrides, job[2])
    except (ArithmeticError, ValueError) as exc:
        return None, str(exc), time.perf_counter() - t0
    if job[2] is not None:    # seeded runs are drawn from their KPIs: those travel back
        run.series = None
        run.seeded = True
    return run, '', time.perf_counter() - t0


def _run_all(jobs: list[tuple[str, str, int | None]], overrides: dict[str, dict[str, Any]],
             workers: int) -> Iterator[tuple[Run | None, str, float]]:
    """Run the jobs in order, in ``workers`` processes (1: in this one); yield their results."""
    if workers <= 1 or len(jobs) < 2:
        for job in jobs:
            yield _job(job, overrides)
        return
    from concurrent.futures import ProcessPoolExecutor
    with ProcessPoolExecutor(max_workers=workers) as pool:
        yield from pool.map(_job, jobs, [overrides] * len(jobs))


def _cell(v: Any, fmt: str) -> str:
    return 'n/a' if v is None else fmt % v


def seed_cell(r: Run) -> str:
    """Return the seed of a run for the tables: '-' where the seed changes nothing."""
    return str(r.kpis['seed']) if has_randomness(r.config) else '-'


def markdown_table(runs: list[Run], seeds: bool = False) -> str:
    """Return the KPI table as Markdown, one row per run (``seeds``: with a seed column)."""
    head = ['scenario', 'law'] + (['seed'] if seeds else []) + ['outcome'] + [
        title for _, title, _ in KPIS]
    lines = ['| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
    for r in runs:
        cells = [r.scenario, r.law] + ([seed_cell(r)] if seeds else []) + [r.kpis['outcome']]
        cells += [_cell(r.kpis[key], fmt) for key, _, fmt in KPIS]
        lines.append('| ' + ' | '.join(cells) + ' |')
    return '\n'.join(lines)


def missing_notes(runs: list[Run]) -> str:
    """Return one line per ``n/a`` of the table: which run, which KPI and why."""
    titles = {key: title for key, title, _ in KPIS}
    return '\n'.join('n/a: %s / %s, %s: %s' % (r.scenario, r.law, titles[key], why)
                     for r in runs for key, why in r.kpis['missing'].items())


def write_outputs(runs: list[Run], out_dir: str, figures: bool = True) -> list[str]:
    """Write kpi.md, kpi.csv, kpi.json and (``figures``) the figures; return the paths."""
    from ship_lab.plots import draw_comparison, draw_seed_spread
    os.makedirs(out_dir, exist_ok=True)
    paths = []
    p = os.path.join(out_dir, 'kpi.md')
    with open(p, 'w', encoding='utf-8') as f:
        notes = '\n'.join(n for n in (reason_notes(runs), missing_notes(runs)) if n)
        f.write(markdown_table(runs, seeds=True) + '\n' + ('\n' + notes + '\n' if notes else ''))
    paths.append(p)
    cols = (['scenario', 'law', 'seed', 'outcome', 'reason_kind', 'reason']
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
    for r in runs if figures else []:
        by_scenario.setdefault(r.scenario, []).append(r)
    for name, group in by_scenario.items():
        title = group[0].config.mission.title or name
        if not any(r.seeded for r in group):
            paths += draw_comparison(group, out_dir, name, title)
        else:
            paths.append(draw_seed_spread([r.kpis for r in group], SEED_PLOTS, out_dir, name,
                                          title))
    return paths


#: KPIs summarised over seeds (``--seeds``): accuracy beside rudder activity.
SEED_KPIS = ('cte_rms_after_approach_m', 'cte_max_after_approach_m', 'time_to_complete_s',
             'rudder_rate_mean_abs_deg_s', 'rudder_reversals_per_min',
             'rudder_saturated_share')
#: (KPI, panel title) of the seeds figure: the KPIs of :data:`SEED_KPIS`.
SEED_PLOTS = tuple((k, t) for k, t, _ in KPIS if k in SEED_KPIS)


def _iv_cell(iv: Interval, fmt: str, n_seeds: int) -> str:
    """Mean [interval] of a KPI; n is said only where fewer than the ``n_seeds`` counted."""
    if iv.mean is None:
        return 'n/a'
    if iv.lo is None:
        return (fmt % iv.mean) + ' (n=1)'
    return '%s [%s, %s]' % (fmt % iv.mean, fmt % iv.lo, fmt % iv.hi) + (
        '' if iv.n == n_seeds else ' (n=%d)' % iv.n)


def seed_summary(runs: list[Run], seeds_of: dict[str, list[int]]) -> tuple[str, dict]:
    """
    Summarise runs over seeds: per scenario and law, each KPI's mean and 95 % interval.

    :returns: (Markdown: one table per scenario, then the significant differences between
        laws per KPI; a JSON-ready dict with every interval and paired test)
    """
    titles = {key: (title, fmt) for key, title, fmt in KPIS}
    lines: list[str] = []
    out: dict = {'level': LEVEL, 'scenarios': {}}
    by_scenario: dict[str, dict[str, dict[int, Run]]] = {}
    for r in runs:
        by_scenario.setdefault(r.scenario, {}).setdefault(r.law, {})[r.kpis['seed']] = r
    for scenario, laws in by_scenario.items():
        seeds = next(v for k, v in seeds_of.items() if load_config(k).name == scenario)
        head = ['law', 'completed'] + [titles[k][0] for k in SEED_KPIS]
        lines += ['', '### %s: mean [95 %% interval] over %d seeds (%d..%d)'
                  % (scenario, len(seeds), seeds[0], seeds[-1]), '',
                  '| ' + ' | '.join(head) + ' |', '|' + '---|' * len(head)]
        js: dict = {'seeds': seeds, 'laws': {}, 'differences': {}}
        values: dict[str, dict[str, list]] = {k: {} for k in SEED_KPIS}
        for law, per_seed in laws.items():
            done = sum(1 for sd in seeds if sd in per_seed
                       and per_seed[sd].kpis['outcome'] == 'completed')
            cells = [law, '%d/%d' % (done, len(seeds))]
            js['laws'][law] = {'completed': done}
            for k in SEED_KPIS:
                vals = [per_seed[sd].kpis.get(k) if sd in per_seed else None for sd in seeds]
                values[k][law] = vals
                iv = interval(vals)
                cells.append(_iv_cell(iv, titles[k][1], len(seeds)))
                js['laws'][law][k] = vars(iv)
            lines.append('| ' + ' | '.join(cells) + ' |')
        lines += ['', 'Significant differences (paired over the seeds, Holm-corrected, '
                  'p < %.2f):' % (1.0 - LEVEL)]
        found = False
        for k in SEED_KPIS:
            tests = pairwise(values[k])
            js['differences'][k] = [dict(vars(t), diff=vars(t.diff),
                                         significant=t.significant) for t in tests]
            for t in tests:
                if not t.significant:
                    continue
                found = True
                fmt = titles[k][1]
                how = ('the same on every seed' if t.deterministic
                       else '[%s, %s], p = %.2g' % (fmt % t.diff.lo, fmt % t.diff.hi,
                                                    t.p_holm))
                lines.append('- %s: %s - %s = %s (%s)'
                             % (titles[k][0], t.a, t.b, fmt % t.diff.mean, how))
        if not found:
            lines.append('- none')
        out['scenarios'][scenario] = js
    return '\n'.join(lines).lstrip('\n'), out


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``compare_laws``."""
    ap = argparse.ArgumentParser(prog='compare_laws', description=__doc__.splitlines()[1])
    cli.add_scenarios(ap, default=DEFAULT_SCENARIOS)
    cli.add_laws(ap, spec_of(GuidanceParams, 'guidance_law').choices, default=LAW_NAMES)
    ap.add_argument('--set', dest='overrides', action='append', default=[],
                    metavar='NODE.KEY=VALUE', help='override a parameter in every run')
    cli.add_plant(ap, PLANT_VARIANTS, default_text="each scenario's", aliases=('--variant',))
    cli.add_ship(ap)
    cli.add_out(ap, 'the KPI tables and figures', default_text='out/compare-<time>')
    cli.add_seeds(ap, "every law on every scenario, and report each KPI's mean with a 95 %% "
                  'interval, the significant differences between laws and a figure of the '
                  'spread over the seeds; a scenario without randomness (no sensor noise, '
                  'GNSS losses or waves) is run once per law, with a notice')
    cli.add_workers(ap, 1, '1', note='the results do not depend on it', aliases=('--jobs',))
    cli.add_quiet(ap, 'progress on stderr')
    return ap


@interruptible('compare_laws')
def main(argv: list[str] | None = None) -> int:
    """Command line of ``compare_laws``."""
    args = build_parser().parse_args(argv)
    argv = sys.argv[1:] if argv is None else argv
    if args.seeds < 0 or args.seeds > MAX_SEEDS:
        print('compare_laws: --seeds must be between 1 and %d, got %d' % (MAX_SEEDS, args.seeds),
              file=sys.stderr)
        return 2
    if not 1 <= args.workers <= 64:
        print('compare_laws: --workers must be between 1 and 64, got %d' % args.workers,
              file=sys.stderr)
        return 2
    if args.first_seed is not None and not 0 <= args.first_seed <= MAX_SEED - MAX_SEEDS:
        print('compare_laws: --first-seed must be between 0 and %d' % (MAX_SEED - MAX_SEEDS),
              file=sys.stderr)
        return 2
    if args.plant:
        args.overrides.append('%s.model_variant=%s' % (NODE_SHIP, args.plant))
    try:
        overrides = parse_set(args.overrides)
        if args.ship:       # the ship file's values, beneath the other overrides
            overrides.setdefault(NODE_SHIP, {})['ship'] = args.ship
        for s in args.scenarios:
            load_config(s, overrides)
    except (ParameterError, ScenarioError) as exc:
        print('compare_laws: %s' % exc, file=sys.stderr)
        return 2
    out = args.out or os.path.join('out', 'compare-%s' % time.strftime('%Y%m%d-%H%M%S'))
    runs: list[Run] = []
    failed = []
    seeds_of: dict[str, list[int]] = {}       # the seeded scenarios' seeds
    for s in args.scenarios:
        cfg = load_config(s, overrides)
        if not args.seeds:
            continue
        if not has_randomness(cfg):
            print('compare_laws: %s has no randomness (no sensor noise, GNSS losses or waves): '
                  'one run per law, not %d seeds' % (s, args.seeds), file=sys.stderr)
            continue
        first = args.first_seed if args.first_seed is not None else cfg.sensors.seed
        seeds_of[s] = list(range(first, first + args.seeds))
    t_all = time.perf_counter()
    jobs = [(s, law, seed) for s in args.scenarios for law in args.laws
            for seed in seeds_of.get(s, [None])]
    bar = Progress('compare_laws', len(jobs), enabled=not args.quiet)
    for (s, law, seed), (run, error, wall) in zip(jobs, _run_all(jobs, overrides, args.workers)):
        what = '%s / %s%s' % (s, law, '' if seed is None else ' / seed %d' % seed)
        if run is None:
            failed.append((what, error))
            print('compare_laws: %s could not be computed: %s' % (what, error),
                  file=sys.stderr)
            bar.advance()
            continue
        runs.append(run)
        bar.advance(what='%s: %s in %.1f s' % (what, run.kpis['outcome'], wall))
    bar.close()
    if not runs:
        print('compare_laws: no run could be computed', file=sys.stderr)
        return 1
    if overrides:
        print('Overrides in every run: %s' % ', '.join(args.overrides))
    seeded = [r for r in runs if r.seeded]
    single = [r for r in runs if not r.seeded]
    seed_text, summary = seed_summary(seeded, seeds_of) if seeded else ('', {})
    if seeded:
        print(seed_text)
        print('\n%d runs in %.0f s wall' % (len(runs), time.perf_counter() - t_all))
    if single:
        if seeded:
            print()
        print(markdown_table(single))
        notes = '\n'.join(n for n in (reason_notes(single), missing_notes(single)) if n)
        if notes:
            print('\n' + notes)
    try:
        os.makedirs(out, exist_ok=True)
        if seeded:
            for name, body in (('seeds.md', seed_text + '\n'),
                               ('seeds.json', json.dumps(summary, indent=2))):
                with open(os.path.join(out, name), 'w', encoding='utf-8') as f:
                    f.write(body)
                print('written: %s' % os.path.join(out, name))
        paths = write_outputs(runs, out)
        for p in paths:
            print('written: %s' % p)
        info = report.run_info(
            'compare_laws', argv, scenarios=', '.join(args.scenarios), laws=', '.join(args.laws),
            plant_variant=plant_text(args.plant, runs), seeds=seeds_text(args, seeds_of),
            overrides=', '.join(args.overrides) or 'none', workers=args.workers,
            runs=len(jobs), wall_time='%.1f s' % (time.perf_counter() - t_all))
        print('written: %s' % report.write(out, html_report(
            info, runs, seed_text, failed, [p for p in paths if p.endswith('.png')])))
    except OSError as exc:
        print('compare_laws: cannot write output: %s' % exc, file=sys.stderr)
        return 1
    return 1 if failed else 0


def plant_text(plant: str | None, runs: list[Run]) -> str:
    """Return the plant variant of the runs: the one asked for, or each scenario's."""
    if plant:
        return plant
    return ', '.join(sorted({'%s: %s' % (r.scenario, r.config.ship.model_variant)
                             for r in runs}))


def seeds_text(args: argparse.Namespace, seeds_of: dict[str, list[int]]) -> str:
    """Return which seeds ran: per seeded scenario, and the scenarios without randomness."""
    if not args.seeds:
        return "none asked for (each scenario's own seed)"
    parts = ['%s: %d seeds, %d..%d' % (s, len(v), v[0], v[-1]) for s, v in seeds_of.items()]
    plain = [s for s in args.scenarios if s not in seeds_of]
    if plain:
        parts.append('no randomness, one run per law: %s' % ', '.join(plain))
    return '; '.join(parts)


def outcome_counts(runs: list[Run]) -> tuple[list[str], list[list[Any]]]:
    """Return (head, rows): per scenario and law, how many runs ended in each reason kind."""
    kinds = list(REASON_KINDS) + sorted({r.kpis['reason_kind'] for r in runs}
                                        - set(REASON_KINDS))
    kinds = [k for k in kinds if any(r.kpis['reason_kind'] == k for r in runs)]
    groups: dict[tuple[str, str], list[Run]] = {}
    for r in runs:
        groups.setdefault((r.scenario, r.law), []).append(r)
    rows = [[s, law] + [sum(1 for r in g if r.kpis['reason_kind'] == k) for k in kinds]
            for (s, law), g in groups.items()]
    return ['scenario', 'law'] + kinds, rows


def html_report(info: list, runs: list[Run], seed_text: str, failed: list[tuple[str, str]],
                figures: list[str]) -> str:
    """Return the study's page: what was run, the tables, the outcomes, the failures, figures."""
    parts = []
    if seed_text:
        parts.append(report.section(
            'KPIs over the seeds: mean [95 % interval], and the paired tests',
            report.markdown(seed_text)))
    head, rows = outcome_counts(runs)
    parts.append(report.section('Outcomes: runs per reason kind', report.table(head, rows)))
    bad = [r for r in runs if r.kpis['reason_kind'] != 'completed']
    parts.append(report.section(
        'Runs that did not complete (%d) and runs that could not be computed (%d)'
        % (len(bad), len(failed)),
        report.table(['run', 'seed', 'reason kind', 'reason'],
                     [[r.scenario + ' / ' + r.law, seed_cell(r), r.kpis['reason_kind'],
                       r.kpis['reason'] or r.kpis['outcome']] for r in bad]
                     + [[what, '', 'not computed', error] for what, error in failed])
        if bad or failed else report.paragraph('Every run completed.')))
    missing = missing_notes(runs)
    parts.append(report.section(
        'Every run', report.markdown(markdown_table(runs, seeds=True)),
        report.pre(missing) if missing else ''))
    parts.append(report.section('Figures', *(report.figure(p) for p in figures)))
    return report.page('compare_laws: guidance laws compared', info, parts)


if __name__ == '__main__':
    sys.exit(main())
