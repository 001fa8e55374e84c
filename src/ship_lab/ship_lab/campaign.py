"""
Campaigns: many variations of one scenario run on Dask (``campaign SPEC.yaml``).

A spec (YAML) names a base scenario and axes to vary: a grid (every combination) or a seeded
random sample. The runs are grouped into batches that :func:`ship_mission.fleet.run_fleet` can
step together (same plant variant, path type and law), cut into chunks, and each chunk is one
Dask task on a local cluster (one single-threaded worker process per core) or on an existing
cluster (``--scheduler tcp://host:port``). Each run gives one row: its inputs, its outcome
(:func:`classify`) and its KPIs (:func:`ship_mission.metrics.compute_metrics`), written as
``runs.parquet``, with a failure map and KPI distributions per law (PNG), and ``report.html``:
one self-contained page with what was run (the command, the spec, the base scenario), the
outcome counts, the figures embedded and every run that did not complete on the path, with
its reason kind and reason. Progress per run on stderr (``--quiet``: none).

Outcomes, precisely (docs/campaigns.md), from the run's ``reason_kind`` (what ended it, as
``run_batch`` and the fleet record it) and, for runs that reached the time limit, its series:

* ``completed_on_path``: the last waypoint was reached and the heading never turned through
  more than 360 deg on one leg (:func:`waypoint_manager.mission_check.heading_loops` is 0);
* ``completed_with_loops``: reached, but with at least one such loop;
* ``off_path``: ended because a leg end was passed farther off the path than the bound;
* ``infeasible``: ended by the waypoint manager's confirmed verdict that a leg cannot be made
  good in the estimated current;
* ``circling``: reached the time limit, and in the last ``WINDOW_S`` seconds the heading
  turned through more than 360 deg (range of the unwrapped heading);
* ``no_progress``: reached the time limit, not circling, and the path variable theta* grew by
  less than ``PROGRESS_SHARE`` of what the desired speed through the water would cover in that
  window;
* ``time_limit``: reached the time limit still making progress;
* ``diverged``: the state became NaN or infinite (a numerical failure, never expected);
* ``unknown``: the series does not say what ended it (never from the fleet).

Each row also carries ``reason_kind`` and ``reason`` (the sentence, with the numbers).
The spec's ``max_runs`` (default :data:`MAX_RUNS`) bounds the runs: a larger grid or sample is
refused with its count before any run is built, and the spec is validated in time linear in
the number of axis values, not of runs (each value once against the base scenario).
"""

import argparse
import dataclasses
import itertools
import math
import os
import sys
import time
from typing import Any, Sequence

import numpy as np

from ship_common import cli
from ship_common.interrupts import interruptible
from ship_common.params import ParameterError
from ship_common.progress import Progress
from ship_common.scenario import read_yaml, resolve_scenario, ScenarioError
from ship_mission.metrics import compute_metrics, SCALAR_METRICS, scalar_metrics_batch
from ship_mission.suite_config import (load_config, NODE_AUTOPILOT, NODE_GUIDANCE, NODE_MISSION,
                                       NODE_SHIP, NODE_WAYPOINTS, SuiteConfig)
from ship_mission.time_series import (COMPLETED, DIVERGED, INFEASIBLE, OFF_PATH, REASON_KINDS,
                                      TIME_LIMIT, UNKNOWN)
from waypoint_manager.mission_check import heading_loops

#: Axes a spec may vary: name -> (scenario section, parameter, kind).
AXES: dict[str, tuple[str, str, type]] = {
    'x0': (NODE_SHIP, 'x0', float),
    'y0': (NODE_SHIP, 'y0', float),
    'psi0_deg': (NODE_SHIP, 'psi0_deg', float),
    'current_speed': (NODE_SHIP, 'current_speed', float),
    'current_direction_deg': (NODE_SHIP, 'current_direction_deg', float),
    'delta': (NODE_GUIDANCE, 'delta', float),
    'model_variant': (NODE_SHIP, 'model_variant', str),
    'ship': (NODE_SHIP, 'ship', str),
    'path_type': (NODE_WAYPOINTS, 'path_type', str),
    'guidance_law': (NODE_GUIDANCE, 'guidance_law', str),
    # Sensors, sea state and the autopilot's wave filter (ship_sim.sensors, ship_sim.waves):
    # runs with any of them on go through run_batch one by one (the fleet does not model them).
    'seed': (NODE_SHIP, 'seed', int),
    'sensor_noise': (NODE_SHIP, 'sensor_noise', bool),
    'sensor_delay': (NODE_SHIP, 'sensor_delay', float),
    'gnss_loss_probability': (NODE_SHIP, 'gnss_loss_probability', float),
    'gnss_outage_rate': (NODE_SHIP, 'gnss_outage_rate', float),
    'wave_yaw_rms_deg': (NODE_SHIP, 'wave_yaw_rms_deg', float),
    'wave_sway_rms': (NODE_SHIP, 'wave_sway_rms', float),
    'wave_peak_period': (NODE_SHIP, 'wave_peak_period', float),
    'drift_speed': (NODE_SHIP, 'drift_speed', float),
    'drift_direction_deg': (NODE_SHIP, 'drift_direction_deg', float),
    'wave_filter': (NODE_AUTOPILOT, 'wave_filter', str),
}
SPEC_KEYS = ('base', 'sampling', 'samples', 'seed', 'time_limit', 'chunk_size', 'max_runs',
             'axes')
#: The one home of the outcome vocabulary: the outcomes :func:`classify` gives for each
#: reason kind of a mission (:data:`ship_mission.time_series.REASON_KINDS`, what ended it),
#: each with its colour on the failure map. A reason kind without an entry (or an entry that
#: is no reason kind) stops the import, so the two cannot drift apart.
OUTCOMES_OF: dict[str, tuple[tuple[str, str], ...]] = {
    COMPLETED: (('completed_on_path', 'tab:green'), ('completed_with_loops', 'tab:olive')),
    OFF_PATH: ((OFF_PATH, 'tab:brown'),),
    INFEASIBLE: ((INFEASIBLE, 'tab:blue'),),
    TIME_LIMIT: (('circling', 'tab:red'), ('no_progress', 'tab:purple'),
                 (TIME_LIMIT, 'tab:orange')),
    DIVERGED: ((DIVERGED, 'black'),),
    UNKNOWN: ((UNKNOWN, 'tab:gray'),),
}
if set(OUTCOMES_OF) != set(REASON_KINDS):
    raise ImportError('campaign.OUTCOMES_OF maps %s, the reason kinds are %s'
                      % (sorted(OUTCOMES_OF), sorted(REASON_KINDS)))
#: Every outcome, in the order of the reason kinds.
OUTCOMES = tuple(o for kind in REASON_KINDS for o, _ in OUTCOMES_OF[kind])
#: The reason kind of each outcome.
KIND_OF = {o: kind for kind in REASON_KINDS for o, _ in OUTCOMES_OF[kind]}
#: The failure map's colour of each outcome; :data:`OTHER_COLOUR` for a kind outside
#: :data:`OUTCOMES` (from a newer worker or table), drawn rather than refused.
OUTCOME_COLOURS = {o: c for kind in REASON_KINDS for o, c in OUTCOMES_OF[kind]}
OTHER_COLOUR = 'tab:pink'
WINDOW_S = 300.0        # [s] final window judged for circling and progress
PROGRESS_SHARE = 0.1    # [-] share of the desired speed that counts as progress
#: Columns run_fleet records for the KPIs and the outcome.
RECORD = ('t', 'x', 'y', 'psi', 'u', 'v', 'delta_c', 'delta', 'y_e', 'psi_d', 'leg', 'theta',
          'u_r')
#: Runs per Dask task at most, when the spec leaves chunk_size out: a fleet step costs about
#: 1 ms plus 2 us per run (numpy's per-call floor), so 2048 runs spend 80 % of a step on the
#: runs themselves (docs/fast_lab.md, measured).
MAX_CHUNK = 2048
#: Runs a spec may give at most unless it sets ``max_runs``.
MAX_RUNS = 5000
#: The largest ``max_runs`` a spec may set.
MAX_RUNS_LIMIT = 1_000_000


class SpecError(ValueError):
    """A campaign spec was refused (one line, for the command line)."""


# --- spec ----------------------------------------------------------------------------------
def _axis_values(name: str, value: Any, sampling: str) -> Any:
    kind = AXES[name][2]
    if isinstance(value, dict):
        if sampling != 'random' or set(value) != {'uniform'} or kind is not float:
            raise SpecError('axes.%s: {uniform: [low, high]} is for numeric axes of a random '
                            'sample only' % name)
        lo_hi = value['uniform']
        if (not isinstance(lo_hi, list) or len(lo_hi) != 2
                or not all(_is_number(v) for v in lo_hi) or not lo_hi[0] < lo_hi[1]):
            raise SpecError('axes.%s: uniform needs [low, high], finite numbers with low < high'
                            % name)
        return ('uniform', float(lo_hi[0]), float(lo_hi[1]))
    values = value if isinstance(value, list) else [value]
    if not values:
        raise SpecError('axes.%s: needs at least one value' % name)
    for v in values:
        if kind is float and not _is_number(v):
            raise SpecError('axes.%s: %r is not a finite number' % (name, v))
        if kind is str and not isinstance(v, str):
            raise SpecError('axes.%s: %r is not a name' % (name, v))
        if kind is int and not (_is_number(v) and float(v).is_integer()):
            raise SpecError('axes.%s: %r is not a whole number' % (name, v))
        if kind is bool and not isinstance(v, bool):
            raise SpecError('axes.%s: %r is not true or false' % (name, v))
    return [float(v) if kind is float else int(v) if kind is int else v for v in values]


def _is_number(v: Any) -> bool:
    return (isinstance(v, (int, float)) and not isinstance(v, bool)
            and math.isfinite(float(v)))


def expand_spec(spec: Any) -> tuple[str, list[dict[str, Any]], dict[str, Any]]:
    """
    Check a spec and expand it into runs.

    :returns: (base scenario path, one dict of axis values per run, options: time_limit,
        chunk_size)
    :raises SpecError: naming the offending key
    """
    if not isinstance(spec, dict):
        raise SpecError('the spec must be a mapping with keys %s' % ', '.join(SPEC_KEYS))
    unknown = sorted(set(spec) - set(SPEC_KEYS))
    if unknown:
        raise SpecError('unknown key %r (known: %s)' % (unknown[0], ', '.join(SPEC_KEYS)))
    if not isinstance(spec.get('base'), str):
        raise SpecError('base: needs a scenario name or path')
    try:
        base = resolve_scenario(spec['base'])
    except ScenarioError as exc:
        raise SpecError('base: %s' % exc) from None
    sampling = spec.get('sampling', 'grid')
    if sampling not in ('grid', 'random'):
        raise SpecError('sampling: must be grid or random, got %r' % (sampling,))
    axes = spec.get('axes', {})
    if not isinstance(axes, dict):
        raise SpecError('axes: must be a mapping of axis name to values')
    for name in axes:
        if name not in AXES:
            raise SpecError('axes: unknown axis %r (known: %s)' % (name, ', '.join(AXES)))
    values = {name: _axis_values(name, v, sampling) for name, v in axes.items()}
    opts: dict[str, Any] = {'time_limit': None, 'chunk_size': None, 'max_runs': MAX_RUNS}
    for key in ('samples', 'seed', 'chunk_size'):
        if key in spec and not (isinstance(spec[key], int) and not isinstance(spec[key], bool)
                                and spec[key] >= (0 if key == 'seed' else 1)):
            raise SpecError('%s: must be a whole number >= %d, got %r'
                            % (key, 0 if key == 'seed' else 1, spec[key]))
    if 'chunk_size' in spec:
        opts['chunk_size'] = spec['chunk_size']
    max_runs = spec.get('max_runs', MAX_RUNS)
    if not (isinstance(max_runs, int) and not isinstance(max_runs, bool)
            and 1 <= max_runs <= MAX_RUNS_LIMIT):
        raise SpecError('max_runs: must be a whole number in [1, %d], got %r'
                        % (MAX_RUNS_LIMIT, max_runs))
    opts['max_runs'] = max_runs
    if 'time_limit' in spec:
        if not (_is_number(spec['time_limit']) and spec['time_limit'] > 0):
            raise SpecError('time_limit: must be a positive number of seconds, got %r'
                            % (spec['time_limit'],))
        opts['time_limit'] = float(spec['time_limit'])
    if sampling == 'grid':
        for key in ('samples', 'seed'):
            if key in spec:
                raise SpecError('%s: is for sampling: random only' % key)
        names = list(values)
        count = math.prod(len(values[n]) for n in names)
        _check_count(count, max_runs)
        runs = [dict(zip(names, combo)) for combo in itertools.product(
            *(values[n] for n in names))]
    else:
        if 'samples' not in spec or 'seed' not in spec:
            raise SpecError('sampling: random needs samples and seed')
        _check_count(spec['samples'], max_runs)
        rng = np.random.default_rng(spec['seed'])
        runs = [{} for _ in range(spec['samples'])]
        for name, vals in values.items():
            if isinstance(vals, tuple):
                draw = rng.uniform(vals[1], vals[2], len(runs))
                for r, d in zip(runs, draw):
                    r[name] = float(d)
            else:
                pick = rng.integers(0, len(vals), len(runs))
                for r, i in zip(runs, pick):
                    r[name] = vals[int(i)]
    return base, runs, opts


def _check_count(count: int, max_runs: int) -> None:
    """Refuse a spec that gives more runs than ``max_runs``, with the count."""
    if count > max_runs:
        raise SpecError('the spec gives %d runs, more than max_runs = %d (set max_runs, at most '
                        '%d, to run more)' % (count, max_runs, MAX_RUNS_LIMIT))


def config_for(base: str, run: dict[str, Any], time_limit: float | None = None) -> SuiteConfig:
    """Build (and validate) the configuration of one run: the base plus its axis values."""
    overrides: dict[str, dict[str, Any]] = {}
    for name, value in run.items():
        section, key, _ = AXES[name]
        overrides.setdefault(section, {})[key] = value
    if time_limit is not None:
        overrides.setdefault(NODE_MISSION, {})['time_limit'] = time_limit
    return load_config(base, overrides)


#: The SuiteConfig fields that hold each scenario section's parameters.
_FIELDS = {NODE_SHIP: ('ship', 'sensors', 'waves'), NODE_WAYPOINTS: ('waypoints',),
           NODE_GUIDANCE: ('guidance',), NODE_AUTOPILOT: ('autopilot',)}


def _section_field(cfg: SuiteConfig, section: str, key: str) -> str | None:
    """Return the SuiteConfig field whose parameters hold ``section.key`` (None if none)."""
    return next((f for f in _FIELDS[section] if hasattr(getattr(cfg, f), key)), None)


def _section_params(cfg: SuiteConfig, section: str, key: str) -> Any:
    """Return the parameter object of ``cfg`` that holds ``section.key`` (None if none)."""
    field = _section_field(cfg, section, key)
    return None if field is None else getattr(cfg, field)


def configs_for(base: str, runs: Sequence[dict[str, Any]],
                time_limit: float | None = None) -> list[SuiteConfig]:
    """
    :func:`config_for` for many runs, the scenario read once per distinct set of axis names.

    Each run's sections are the base's with its axis values replaced (each section validated
    again by its class): the same configuration as :func:`config_for`, without reading and
    checking the scenario file per run (``raw`` stays the base's).
    """
    bases: dict[tuple[str, ...], SuiteConfig] = {}
    out = []
    for run in runs:
        names = tuple(sorted(run))
        if names not in bases:
            bases[names] = config_for(base, run, time_limit)
        cfg = bases[names]
        changes: dict[str, dict[str, Any]] = {}
        for name, value in run.items():
            section, key, _ = AXES[name]
            field = _section_field(cfg, section, key)
            assert field is not None, name      # checked by _check_axis_is_a_parameter
            changes.setdefault(field, {})[key] = value
        out.append(dataclasses.replace(cfg, **{
            field: dataclasses.replace(getattr(cfg, field), **vals)
            for field, vals in changes.items()}))
    return out


def _check_axis_is_a_parameter(cfg: SuiteConfig, names: Sequence[str]) -> None:
    for name in names:
        section, key, _ = AXES[name]
        if _section_params(cfg, section, key) is None:
            raise SpecError('axes.%s: this build has no parameter %s.%s' % (name, section, key))


# --- outcome and row -----------------------------------------------------------------------
def classify(ts: Any, desired_speed: float, window_s: float = WINDOW_S,
             progress_share: float = PROGRESS_SHARE, loops: int | None = None) -> str:
    """
    Classify a run's outcome (module docstring) from its ``reason_kind`` and its series.

    :param desired_speed: surge speed through the water the governor holds [m/s]
    :param loops: the series' heading loops when already counted (``heading_loops``)
    """
    t, psi, theta = ts['t'], ts['psi'], ts['theta']
    kind = ts.reason_kind
    if kind == DIVERGED or not (np.all(np.isfinite(ts['x'])) and np.all(np.isfinite(ts['y']))
                                and np.all(np.isfinite(psi))):
        return DIVERGED
    if kind == COMPLETED:
        if loops is None:
            loops = heading_loops(psi, ts['leg'])
        return 'completed_with_loops' if loops else 'completed_on_path'
    if kind != TIME_LIMIT:      # off_path, infeasible, unknown: the kind's one outcome
        return OUTCOMES_OF.get(kind, OUTCOMES_OF[UNKNOWN])[0][0]
    last = t >= t[-1] - window_s
    turned = np.unwrap(psi[last])
    if float(np.max(turned) - np.min(turned)) > 2.0 * math.pi:
        return 'circling'
    span = float(t[-1] - t[last][0])
    if float(theta[-1] - theta[last][0]) < progress_share * desired_speed * span:
        return 'no_progress'
    return 'time_limit'


def _row(run_id: int, run: dict[str, Any], cfg: SuiteConfig, ts: Any,
         metrics: dict | None = None, loops: int | None = None) -> dict[str, Any]:
    """
    One run's row: its axis values, outcome, reason and scalar KPIs.

    :param metrics: its :func:`ship_mission.metrics.scalar_metrics`, when already computed
        (default: :func:`ship_mission.metrics.compute_metrics` here)
    :param loops: its heading loops, when already counted
    """
    row: dict[str, Any] = {'run': run_id}
    for name, (section, key, _) in AXES.items():
        params = _section_params(cfg, section, key)
        if params is not None:
            row[name] = getattr(params, key)
    row['guidance_law'] = cfg.guidance.guidance_law
    row['outcome'] = classify(ts, cfg.ship.desired_speed, loops=loops)
    row['reason_kind'] = ts.reason_kind
    row['reason'] = ts.reason
    m = compute_metrics(ts, delta_max=cfg.autopilot.delta_max) if metrics is None else metrics
    missing = m.get('missing', {})
    for key, value in m.items():
        if isinstance(value, (bool, int, float)):   # the per-leg dicts stay out
            row[key] = value
    for key in SCALAR_METRICS:     # every row has every column (Parquet takes the first's)
        if key not in row:
            row[key] = None        # not computable for this run: null, why in 'missing'
    row['missing'] = '; '.join('%s: %s' % kv for kv in sorted(missing.items()))
    row['end_time_s'] = float(ts.end_time)
    return row


def _rows_batch(runs: Sequence[tuple[int, dict[str, Any]]], cfgs: Sequence[SuiteConfig],
                series: Sequence[Any]) -> list[dict[str, Any]]:
    """
    Return the rows of a batch: :func:`_row`'s, with the KPIs of the runs given to it.

    :func:`ship_mission.metrics.scalar_metrics_batch` per rudder limit (one in a fleet's
    batch); its heading loops serve :func:`classify` too (not counted twice).
    """
    metrics: list[dict] = [{} for _ in cfgs]
    loops: list[int | None] = [None] * len(cfgs)
    by_limit: dict[float, list[int]] = {}
    for i, cfg in enumerate(cfgs):
        by_limit.setdefault(cfg.autopilot.delta_max, []).append(i)
    for delta_max, idx in by_limit.items():
        counted: list[int | None] = []
        for i, m, n in zip(idx, scalar_metrics_batch([series[i] for i in idx], delta_max,
                                                     loops=counted), counted):
            metrics[i], loops[i] = m, n
    return [_row(i, run, cfg, ts, m, n) for (i, run), cfg, ts, m, n
            in zip(runs, cfgs, series, metrics, loops)]


#: Fleets a campaign may run its batches with: ``auto`` is the compiled one when JAX is
#: installed, else numpy (with a one-line notice).
ENGINES = ('auto', 'compiled', 'numpy')


def pick_engine(engine: str = 'auto') -> tuple[str, str]:
    """
    Return the fleet to run batches with ('compiled' or 'numpy') and a notice ('' for none).

    :raises SpecError: ``compiled`` asked for without JAX installed
    """
    from ship_mission.compiled_fleet import available
    if engine not in ENGINES:
        raise SpecError('engine must be one of %s, not %r' % (ENGINES, engine))
    if engine == 'numpy':
        return 'numpy', ''
    if available():
        return 'compiled', ''
    if engine == 'compiled':
        raise SpecError('engine compiled: jax is not installed (pip install -r requirements.txt)')
    return 'numpy', ('campaign: jax is not installed: the numpy fleet runs the batches '
                     '(slower; pip install -r requirements.txt for the compiled fleet)')


def _compiled_here() -> bool:
    """Return whether this process (a worker, perhaps on another machine) has JAX."""
    from ship_mission.compiled_fleet import available
    return available()


def run_chunk(base: str, runs: list[tuple[int, dict[str, Any]]],
              time_limit: float | None, engine: str = 'numpy',
              progress_topic: str | None = None) -> tuple[list[dict[str, Any]], float]:
    """
    One Dask task: run these runs as one batch; return their rows and the CPU time [s].

    :param engine: 'compiled' (:func:`ship_mission.compiled_fleet.run_fleet_compiled`) or
        'numpy' (:func:`ship_mission.fleet.run_fleet`); runs with sensors or waves, or an
        autopilot wave filter on the compiled path, go through the fleet that models them,
        and a worker without JAX runs the numpy fleet. Every row's KPIs are
        :func:`ship_mission.metrics.compute_metrics`' (the compiled fleet's through
        ``scalar_metrics_batch``, which also gives the heading loops).
    :param progress_topic: the Dask event topic to which the runs ended so far are logged as
        they end (:func:`_progress_reporter`; the compiled fleet reports at the chunk's end)
    """
    from ship_mission.closed_loop import run_batch
    from ship_mission.fleet import run_fleet
    cpu0 = time.process_time()
    cfgs = configs_for(base, [run for _, run in runs], time_limit)
    report = _progress_reporter(progress_topic, runs)
    if any(c.sensors.active or c.waves.active for c in cfgs):
        series = []
        for c in cfgs:                            # sensors and waves: one by one
            series.append(run_batch(c))
            if report is not None:
                report(len(series))
    elif engine == 'compiled' and cfgs[0].autopilot.wave_filter == 'none' and _compiled_here():
        from ship_mission.compiled_fleet import run_fleet_compiled
        series = run_fleet_compiled(cfgs, RECORD)
        return _rows_batch(runs, cfgs, series), time.process_time() - cpu0
    else:
        series = run_fleet(cfgs, RECORD, on_end=report)
    rows = [_row(i, run, cfg, ts) for (i, run), cfg, ts in zip(runs, cfgs, series)]
    return rows, time.process_time() - cpu0


def _progress_reporter(topic: str | None, runs: Sequence[tuple[int, dict[str, Any]]]
                       ) -> Any:
    """
    Return a callback that logs a chunk's runs ended so far to the Dask event ``topic``.

    The event is ``(first run number of the chunk, runs ended)``; None without a topic or
    outside a Dask worker (a chunk run in-process).
    """
    if topic is None or not runs:
        return None
    try:
        from distributed import get_worker
        worker = get_worker()
    except (ImportError, ValueError):
        return None
    first = int(runs[0][0])

    def report(ended: int) -> None:
        worker.log_event(topic, (first, int(ended)))
    return report


#: Axes whose values put runs in different batches (the fleet's per-run fields are the others).
GROUP_AXES = ('model_variant', 'ship', 'path_type', 'guidance_law')


def _validate_axis_values(base: str, runs: list[dict[str, Any]],
                          time_limit: float | None) -> None:
    """
    Validate each axis value once against the base scenario (time linear in the values).

    The axes' parameters are range-checked one by one (no check ties two of them), so a run
    is valid when each of its values is: each distinct value is checked once, with the first
    run's other values, and the first run as a whole.
    """
    if not runs:
        return
    first = runs[0]
    try:
        cfg = config_for(base, first, time_limit)
    except (ParameterError, ScenarioError) as exc:
        raise SpecError('run 0 (%s): %s' % (', '.join('%s=%s' % kv for kv in first.items()),
                                            exc)) from None
    _check_axis_is_a_parameter(cfg, list(first))
    seen: set[tuple[str, Any]] = set()
    for i, run in enumerate(runs):
        for name, value in run.items():
            if (name, value) in seen:
                continue
            seen.add((name, value))
            section, key, _ = AXES[name]
            params = _section_params(cfg, section, key)
            try:
                dataclasses.replace(params, **{key: value})
            except ParameterError as exc:
                raise SpecError('run %d (%s): %s' % (i, ', '.join(
                    '%s=%s' % kv for kv in run.items()), exc)) from None


def plan_chunks(base: str, runs: list[dict[str, Any]], time_limit: float | None,
                chunk_size: int | None, workers: int = 1
                ) -> list[list[tuple[int, dict[str, Any]]]]:
    """
    Validate every run's configuration; group by batch key and cut into chunks.

    Without a ``chunk_size``, each group is one chunk, or is cut into as many as there are
    workers per group when there are fewer groups than workers (at most :data:`MAX_CHUNK`
    runs a chunk): a step of the vectorised loop costs about the same for 16 or 256 runs, so
    few big chunks are fast, as long as every worker has one.
    """
    from ship_mission.fleet import batch_key
    _validate_axis_values(base, runs, time_limit)
    groups: dict[tuple, list[tuple[int, dict[str, Any]]]] = {}
    keys: dict[tuple, tuple] = {}      # the batch key of each combination of group axes
    for i, run in enumerate(runs):
        sig = tuple((name, run[name]) for name in sorted(run) if name in GROUP_AXES)
        if sig not in keys:
            try:
                keys[sig] = batch_key(config_for(base, run, time_limit))
            except (ParameterError, ScenarioError) as exc:
                raise SpecError('run %d (%s): %s' % (i, ', '.join(
                    '%s=%s' % kv for kv in run.items()), exc)) from None
        groups.setdefault(keys[sig], []).append((i, run))
    chunks = []
    per_group = max(1, workers // len(groups))
    for members in groups.values():
        size = chunk_size or min(MAX_CHUNK, math.ceil(len(members) / per_group))
        n = max(1, math.ceil(len(members) / size))
        # Dealt out in turn, so that each chunk holds a spread of every axis (and of run
        # lengths): the chunks of a grid then take about as long as each other.
        chunks.extend(members[j::n] for j in range(n))
    return chunks


# --- running on Dask -----------------------------------------------------------------------
def start_local_cluster(workers: int | None = None) -> Any:
    """Start a LocalCluster on 127.0.0.1: one single-threaded worker per core, no dashboard."""
    from distributed import LocalCluster
    return LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                        processes=True, host='127.0.0.1', dashboard_address=None)


def warm_up_workers(client: Any, engine: str) -> None:
    """Import and set up JAX in every worker once (part of the cluster's start, not a run)."""
    if engine == 'compiled':
        from ship_mission.compiled_fleet import warm_up
        client.run(warm_up)


def run_campaign(client: Any, base: str, runs: list[dict[str, Any]], opts: dict[str, Any],
                 progress: bool = True) -> tuple[list[dict[str, Any]], dict[str, Any]]:
    """
    Run every run on the cluster behind ``client``; return the rows (in run order) and stats.

    The stats: the fleet that ran the batches (``engine``, :func:`pick_engine` of
    ``opts['engine']``), wall time [s], runs and control steps per second of wall time, and
    control steps per second of the tasks' own CPU time (what one free core would give,
    whatever else the machine runs).
    """
    import queue
    import uuid
    workers = max(len(client.scheduler_info()['workers']), 1)
    chunks = plan_chunks(base, runs, opts['time_limit'], opts['chunk_size'], workers)
    engine, notice = pick_engine(opts.get('engine', 'auto'))
    if notice and progress:
        print(notice, file=sys.stderr)
    bar = Progress('campaign', len(runs), enabled=progress)
    # Runs ended per chunk (keyed by its first run), from the chunks' events as their runs
    # end and, as the authority, from each finished chunk.
    events: queue.Queue = queue.Queue()
    topic = 'ship_lab-campaign-%s' % uuid.uuid4().hex if progress else None
    if topic is not None:
        client.subscribe_topic(topic, lambda event: events.put(event[1]))
    t0 = time.perf_counter()
    futures = {client.submit(run_chunk, base, c, opts['time_limit'], engine, topic,
                             pure=False): c for c in chunks}
    ended: dict[int, int] = {}
    rows: list[dict[str, Any]] = []
    cpu = 0.0
    pending = set(futures)
    try:
        while pending:
            try:        # every event that came, in order, before the chunks that finished
                event = events.get(timeout=0.2)
                while True:
                    first, n = event
                    ended[first] = max(ended.get(first, 0), n)
                    bar.update(sum(ended.values()))
                    event = events.get_nowait()
            except queue.Empty:
                pass
            for fut in [f for f in pending if f.done()]:
                pending.discard(fut)
                chunk_rows, chunk_cpu = fut.result()
                rows.extend(chunk_rows)
                cpu += chunk_cpu
                ended[futures[fut][0][0]] = len(chunk_rows)
                bar.update(sum(ended.values()))
    finally:
        if topic is not None:
            client.unsubscribe_topic(topic)
    wall = time.perf_counter() - t0
    bar.close()
    rows.sort(key=lambda r: r['run'])
    steps = float(sum(r['samples'] for r in rows))
    return rows, {'engine': engine, 'wall_s': wall, 'runs': float(len(rows)), 'steps': steps,
                  'runs_per_s': len(rows) / wall, 'steps_per_s': steps / wall,
                  'tasks': float(len(chunks)), 'cpu_s': cpu, 'steps_per_cpu_s': steps / cpu,
                  'workers': float(workers)}


# --- outputs -------------------------------------------------------------------------------
def write_parquet(rows: list[dict[str, Any]], path: str) -> None:
    """Write the rows as one Parquet table (one row per run)."""
    import pyarrow as pa
    import pyarrow.parquet as pq
    pq.write_table(pa.Table.from_pylist(rows), path)


def outcomes_of(rows: Sequence[dict[str, Any]]) -> list[str]:
    """Return :data:`OUTCOMES` and, after them, any other outcome of ``rows`` (sorted)."""
    return list(OUTCOMES) + sorted({str(r['outcome']) for r in rows} - set(OUTCOMES))


KPI_PLOTS = (('cte_rms_after_approach_m', 'cross-track RMS after approach [m]'),
             ('cte_max_m', 'max |y_e| [m]'), ('time_to_complete_s', 'time to complete [s]'),
             ('rudder_rate_mean_abs_deg_s', 'mean |rudder rate| [deg/s]'))


def plot_failure_map(rows: list[dict[str, Any]], path: str) -> None:
    """Draw current speed x direction, one panel per law, each run a dot coloured by outcome."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    laws = sorted({r['guidance_law'] for r in rows})
    cols = min(3, len(laws))
    nrows = math.ceil(len(laws) / cols)
    fig, axes = plt.subplots(nrows, cols, figsize=(5 * cols, 4.2 * nrows), squeeze=False,
                             sharey=True)
    rng = np.random.default_rng(0)   # jitter so that runs in one grid cell stay visible
    for ax in axes.flat[len(laws):]:
        ax.set_visible(False)
    for ax, law in zip(axes.flat, laws):
        mine = [r for r in rows if r['guidance_law'] == law]
        for outcome in outcomes_of(rows):
            sel = [r for r in mine if r['outcome'] == outcome]
            if not sel:
                continue
            d = np.array([r['current_direction_deg'] for r in sel], float)
            s = np.array([r['current_speed'] for r in sel], float)
            ax.scatter(d + rng.uniform(-3, 3, len(d)), s + rng.uniform(-0.01, 0.01, len(s)),
                       s=14, alpha=0.7, color=OUTCOME_COLOURS.get(outcome, OTHER_COLOUR),
                       label='%s (%d)' % (outcome, len(sel)))
        ax.set_title('%s: %d runs' % (law, len(mine)))
        ax.set_xlabel('current direction (toward, from North) [deg]')
        ax.legend(fontsize=7, loc='best')
        ax.grid(alpha=0.3)
    for row in axes:
        row[0].set_ylabel('current speed [m/s]')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_kpis(rows: list[dict[str, Any]], path: str) -> None:
    """Distributions (box plots) of the main KPIs per law, completed runs only."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    laws = sorted({r['guidance_law'] for r in rows})
    fig, axes = plt.subplots(1, len(KPI_PLOTS), figsize=(4 * len(KPI_PLOTS), 4))
    for ax, (key, label) in zip(axes, KPI_PLOTS):
        data = [np.array([r[key] for r in rows if r['guidance_law'] == law
                          and r['complete'] and r.get(key) is not None
                          and math.isfinite(r[key])])
                for law in laws]
        ax.boxplot([d if len(d) else [np.nan] for d in data], tick_labels=laws)
        ax.set_title(label, fontsize=9)
        ax.tick_params(axis='x', rotation=30)
        ax.grid(alpha=0.3)
    fig.suptitle('KPIs of the completed runs, per law')
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def summary(rows: list[dict[str, Any]]) -> str:
    """Outcome counts per law as a Markdown table: every outcome of :func:`outcomes_of`."""
    laws = sorted({r['guidance_law'] for r in rows})
    outcomes = outcomes_of(rows)
    lines = ['| law | ' + ' | '.join(outcomes) + ' |',
             '|---|' + '---|' * len(outcomes)]
    for law in laws:
        counts = [sum(1 for r in rows if r['guidance_law'] == law and r['outcome'] == o)
                  for o in outcomes]
        lines.append('| %s | ' % law + ' | '.join(str(c) for c in counts) + ' |')
    return '\n'.join(lines)


def failed_rows(rows: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """Return the rows of the runs that did not complete on the path (every outcome but one)."""
    return [r for r in rows if r['outcome'] != 'completed_on_path']


def html_report(title: str, info: list, spec_text: str, rows: list[dict[str, Any]],
                axes: Sequence[str], figures: Sequence[str]) -> str:
    """Return the campaign's page: what was run, outcome counts, figures, every failed run."""
    from ship_lab import report
    present = [o for o in outcomes_of(rows) if any(r['outcome'] == o for r in rows)]
    bad = failed_rows(rows)
    parts = [
        report.section('The spec', report.pre(spec_text)),
        report.section('Outcomes: runs per law (every outcome; present here: %s)'
                       % ', '.join(present), report.markdown(summary(rows))),
        report.section('Figures', *(report.figure(p) for p in figures)),
        report.section(
            'Runs that did not complete on the path (%d of %d)' % (len(bad), len(rows)),
            report.table(['run'] + list(axes) + ['outcome', 'reason kind', 'reason'],
                         [[r['run']] + [r.get(a) for a in axes]
                          + [r['outcome'], r['reason_kind'], r['reason'] or '']
                          for r in bad]) if bad else report.paragraph(
                'Every run completed on the path.')),
    ]
    return report.page(title, info, parts)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser: campaign SPEC.yaml [--scheduler ADDRESS] [--out DIR]."""
    ap = argparse.ArgumentParser(prog='campaign', description=__doc__.splitlines()[1])
    ap.add_argument('spec', metavar='SPEC', help='campaign spec (YAML)')
    ap.add_argument('--scheduler', metavar='ADDRESS',
                    help='address of a running Dask scheduler, tcp://host:port '
                    '(default: a local cluster, one worker process per core)')
    cli.add_workers(ap, None, 'cores', note='of the local cluster')
    cli.add_out(ap, 'runs.parquet and the figures', default_text='out/campaign/<spec name>')
    cli.add_quiet(ap, 'progress bar on stderr', aliases=('--no-progress',))
    ap.add_argument('--engine', choices=ENGINES, default='auto',
                    help='fleet for the batches: compiled (JAX), numpy, or auto (compiled when '
                    'JAX is installed, else numpy with a notice)')
    return ap


@interruptible('campaign')
def main(argv: list[str] | None = None) -> int:
    """Command line: campaign SPEC.yaml [--scheduler ADDRESS] [--out DIR]."""
    import yaml
    from ship_lab import report
    args = build_parser().parse_args(argv)
    argv = sys.argv[1:] if argv is None else argv
    try:
        with open(args.spec, encoding='utf-8') as f:
            spec_text = f.read()
            f.seek(0)
            spec = read_yaml(f)     # as scenario files: 2e2 a number, a key twice refused
        base, runs, opts = expand_spec(spec)
        if not runs:
            raise SpecError('the spec gives no runs')
        plan_chunks(base, runs, opts['time_limit'], opts['chunk_size'])
        opts['engine'] = args.engine
        engine, notice = pick_engine(args.engine)
    except UnicodeDecodeError as exc:
        print('campaign: cannot read %s: not UTF-8 text (byte 0x%02x at offset %d)'
              % (args.spec, exc.object[exc.start], exc.start), file=sys.stderr)
        return 2
    except (OSError, yaml.YAMLError) as exc:
        print('campaign: cannot read %s: %s' % (args.spec, str(exc).splitlines()[0]),
              file=sys.stderr)
        return 2
    except SpecError as exc:
        print('campaign: %s: %s' % (args.spec, exc), file=sys.stderr)
        return 2
    if args.workers is not None and args.workers < 1:
        print('campaign: --workers must be >= 1', file=sys.stderr)
        return 2
    out = args.out or os.path.join('out', 'campaign',
                                   os.path.splitext(os.path.basename(args.spec))[0])
    from distributed import Client
    cluster = None
    try:
        if args.scheduler:
            try:
                client = Client(args.scheduler, timeout=30)
            except (OSError, TimeoutError) as exc:
                print('campaign: cannot reach the scheduler at %s: %s' % (args.scheduler, exc),
                      file=sys.stderr)
                return 1
        else:
            cluster = start_local_cluster(args.workers)
            client = Client(cluster)
        with client:
            workers = len(client.scheduler_info()['workers'])
            warm_up_workers(client, engine)
            if notice and args.quiet:
                print(notice, file=sys.stderr)
            rows, stats = run_campaign(client, base, runs, opts, not args.quiet)
    finally:
        if cluster is not None:
            cluster.close()
    os.makedirs(out, exist_ok=True)
    write_parquet(rows, os.path.join(out, 'runs.parquet'))
    figures = [os.path.join(out, 'failure_map.png'), os.path.join(out, 'kpis_per_law.png')]
    plot_failure_map(rows, figures[0])
    plot_kpis(rows, figures[1])
    axes = list(spec.get('axes') or {})
    info = report.run_info('campaign', argv, spec=args.spec, base_scenario=base,
                           runs=len(rows), axes=', '.join(axes) or 'none',
                           engine='%s fleet' % engine, workers=workers,
                           wall_time='%.1f s' % stats['wall_s'])
    page = report.write(out, html_report('campaign: %s' % os.path.basename(args.spec), info,
                                         spec_text, rows, axes, figures))
    print(summary(rows))
    print('campaign: %d runs, %d control steps in %.1f s on %d workers (%s fleet): '
          '%.1f runs/s, %.0f steps/s' % (stats['runs'], stats['steps'], stats['wall_s'],
                                         workers, engine, stats['runs_per_s'],
                                         stats['steps_per_s']))
    print('campaign: wrote %s (runs.parquet, failure_map.png, kpis_per_law.png)' % out)
    print('campaign: wrote %s' % page)
    return 0


if __name__ == '__main__':
    sys.exit(main())
