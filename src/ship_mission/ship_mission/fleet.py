"""
Many missions stepped together: the in-process closed loop vectorised over runs (numpy).

:func:`run_fleet` runs scenarios that differ only in the fields of :data:`PER_RUN` (initial
pose, current, Delta) as one batch: every state is a numpy array with one element per run, and
each control step is :func:`ship_mission.closed_loop.control_step`, the step of ``run_batch``, on
arrays (plant, governor, reference filter, SMC law and guidance laws are array-agnostic, see
:mod:`ship_common.xp`; both paths have a vectorised ``query_batch``). Runs end at different
times: a run that completed or reached the time limit is recorded up to that step and dropped
from the arrays. A step on arrays costs about the same
for 2 runs as for 200 (numpy's per-call overhead), so when ``scalar_tail`` runs or fewer are
left, each goes on alone with floats through :func:`ship_mission.closed_loop.run_loop` (the same
step): the few long runs at the end of a chunk cost what they cost in run_batch.

The result is one :class:`ship_mission.closed_loop.TimeSeries` per run, equal to run_batch's to
rounding (tested to 1e-9 on the paper scenarios).
"""

import copy
import dataclasses
import math
from typing import Any, Callable, Sequence

import numpy as np

from heading_autopilot.smc import AutopilotState
from ship_common.angles import wrap_to_pi
from ship_common.timeutil import seconds_to_ns, split_ns, to_seconds
from ship_mission.closed_loop import control_step, ControlState, run_loop
from ship_mission.suite_config import OFF_PATH_REASON, SuiteConfig, time_limit_reason
from ship_mission.time_series import COLUMNS, TimeSeries
from ship_sim.esso_osaka import GovernorState, ShipState
from ship_sim.plants import make_plant
from vf_guidance.guidance import initial_guidance_state
from waypoint_manager.path import batch_path_state, make_path

#: Fields that may differ between the runs of one batch, by SuiteConfig section.
PER_RUN: dict[str, tuple[str, ...]] = {
    'ship': ('x0', 'y0', 'psi0_deg', 'current_speed', 'current_direction_deg'),
    'guidance': ('delta',),
}


def _blank(params: Any, names: Sequence[str]) -> Any:
    """Return ``params`` with the fields ``names`` set to their defaults."""
    defaults = {f.name: f.default for f in dataclasses.fields(params) if f.name in names}
    return dataclasses.replace(params, **defaults)


def batch_key(cfg: SuiteConfig) -> tuple:
    """
    Return what runs of one batch must share: everything but :data:`PER_RUN` (and the title).

    Two configurations with equal keys can be stepped together by :func:`run_fleet`.
    """
    return (dataclasses.replace(cfg.mission, title=''), _blank(cfg.ship, PER_RUN['ship']),
            cfg.waypoints, _blank(cfg.guidance, PER_RUN['guidance']), cfg.autopilot)


def _per_run(params: Any, values: dict[str, np.ndarray]) -> Any:
    """
    Return a copy of validated ``params`` whose fields ``values`` hold one element per run.

    Each element was validated when its run's configuration was built; the copy skips the
    dataclass's scalar validation on purpose.
    """
    out = copy.copy(params)
    for name, value in values.items():
        object.__setattr__(out, name, value)
    return out


def _map_arrays(obj: Any, fn: Callable[[np.ndarray], Any]) -> Any:
    """Apply ``fn`` to every numpy array in a state object (named tuples, dataclasses)."""
    if isinstance(obj, np.ndarray):
        return fn(obj)
    if isinstance(obj, tuple):
        vals = [_map_arrays(v, fn) for v in obj]
        return type(obj)(*vals) if hasattr(obj, '_fields') else tuple(vals)
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.replace(obj, **{f.name: _map_arrays(getattr(obj, f.name), fn)
                                           for f in dataclasses.fields(obj)})
    return obj


def _take(obj: Any, keep: np.ndarray) -> Any:
    """Keep the elements ``keep`` (a mask) of every per-run array in a state object."""
    return _map_arrays(obj, lambda a: a[keep] if a.ndim else a)


def _pick(obj: Any, j: int) -> Any:
    """Return element j of every per-run array in a state object, as Python scalars."""
    return _map_arrays(obj, lambda a: a[j].item() if a.ndim else a.item())


#: Runs left in a batch below which each goes on alone (floats): numpy's overhead per
#: operation makes a step on a few runs slower than a few scalar steps.
SCALAR_TAIL = 6


def run_fleet(cfgs: Sequence[SuiteConfig], columns: Sequence[str] = COLUMNS,
              time_limit: float | None = None,
              scalar_tail: int = SCALAR_TAIL) -> list[TimeSeries]:
    """
    Run missions that share a :func:`batch_key` together; return their time series in order.

    :param cfgs: the runs' configurations (they may differ only in :data:`PER_RUN`)
    :param columns: the columns to record (a subset of :data:`ship_mission.time_series.COLUMNS`)
    :param time_limit: in place of the configurations' own (shared) time limit [s]
    :param scalar_tail: with this many runs or fewer left, go on one run at a time
    :raises ValueError: for configurations that differ elsewhere, an unknown column, or
        sensors or waves on (run_batch models them)
    """
    if not cfgs:
        return []
    base = cfgs[0]
    key = batch_key(base)
    for c in cfgs[1:]:
        if batch_key(c) != key:
            raise ValueError('run_fleet: %s differs from %s beyond the per-run fields %s'
                             % (c.name, base.name, PER_RUN))
    sea = [c.name for c in cfgs if c.sensors.active or c.waves.active]
    if sea:
        raise ValueError('run_fleet: %s has sensors or waves on, which the fleet does not '
                         'model; use run_batch' % sea[0])
    bad = [c for c in columns if c not in COLUMNS]
    if bad:
        raise ValueError('run_fleet: unknown columns %s' % bad)
    n = len(cfgs)
    per = {f: np.array([getattr(c.ship, f) for c in cfgs], dtype=float)
           for f in PER_RUN['ship']}
    delta = np.array([c.guidance.delta for c in cfgs], dtype=float)
    vc, beta_c = per['current_speed'], np.radians(per['current_direction_deg'])
    u0 = base.ship.u0
    period_ns = seconds_to_ns(base.mission.control_period)
    dt = period_ns * 1e-9
    limit = base.mission.time_limit if time_limit is None else time_limit
    max_steps = int(math.ceil(limit / dt)) + 2
    path = make_path(base.waypoints)
    zeros = np.zeros(n)
    x = ShipState(np.full(n, u0), zeros, zeros.copy(), per['x0'], per['y0'],
                  wrap_to_pi(np.radians(per['psi0_deg'])), zeros.copy())
    cs = ControlState(batch_path_state(n), initial_guidance_state(n), AutopilotState(),
                      GovernorState())
    buf = {c: np.full((max_steps, n), np.nan) for c in columns}
    col = [(c, COLUMNS.index(c)) for c in columns]
    end = np.zeros(n, dtype=np.int64)
    complete = np.zeros(n, dtype=bool)
    off_path = np.zeros(n, dtype=bool)
    idx = np.arange(n)      # run number of each element of the active arrays
    k = 0
    t_prev = None
    plant = make_plant(base.ship, u0, current=(vc, beta_c))
    gparams = _per_run(base.guidance, {'delta': delta})
    while True:
        if len(idx) <= scalar_tail:
            for j, i in enumerate(idx):
                rows, reached, why, _ = run_loop(cfgs[i], _pick(x, j), _pick(cs, j), limit, k,
                                                 t_prev)
                off_path[i] = bool(why) and not why.startswith('sim-time limit')
                arr = np.array(rows, dtype=float)
                for c, ci in col:
                    buf[c][k:k + len(rows), i] = arr[:, ci]
                end[i] = k + len(rows) - 1
                complete[i] = reached
            break
        t = to_seconds(*split_ns(k * period_ns))   # as the nodes read their stamps
        dt_k = 0.0 if t_prev is None else t - t_prev
        t_prev = t
        row, reached, x_next, cs = control_step(
            t, dt_k, dt, x, cs, plant, path.query_batch, gparams, base.autopilot)
        for c, i in col:
            buf[c][k, idx] = row[i]
        failed = cs.path.failure & ~reached      # a leg end passed off the path
        done = reached | failed | (t >= limit)
        if done.any():
            end[idx[done]] = k
            complete[idx[done]] = reached[done]
            off_path[idx[failed]] = True
            keep = ~done
            if not keep.any():
                break
            x_next, cs = _take((x_next, cs), keep)
            idx, vc, beta_c, delta = idx[keep], vc[keep], beta_c[keep], delta[keep]
            plant = make_plant(base.ship, u0, current=(vc, beta_c))
            gparams = _per_run(base.guidance, {'delta': delta})
        x = x_next
        k += 1
    period = period_ns * 1e-9
    return [TimeSeries({c: buf[c][:end[i] + 1, i].copy() for c in columns}, bool(complete[i]),
                       to_seconds(*split_ns(int(end[i]) * period_ns)),
                       {'scenario': cfgs[i].name, 'title': cfgs[i].mission.title,
                        'guidance_law': cfgs[i].guidance.guidance_law,
                        'control_period': period},
                       _reason(bool(complete[i]), bool(off_path[i]), limit))
            for i in range(n)]


def _reason(complete: bool, off_path: bool, limit: float) -> str:
    """Why a run ended, as :func:`ship_mission.closed_loop.run_loop` says it."""
    if complete:
        return ''
    if off_path:
        return OFF_PATH_REASON
    return time_limit_reason(limit)
