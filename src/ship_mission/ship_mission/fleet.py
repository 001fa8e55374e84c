"""
Many missions stepped together: the in-process closed loop vectorised over runs (numpy).

:func:`run_fleet` runs scenarios that differ only in the fields of :data:`PER_RUN` (initial
pose, current, Delta) as one batch: every state is a numpy array with one element per run, and
each control step is :func:`ship_mission.closed_loop.control_step`, the step of ``run_batch``, on
arrays (plant, governor, reference filter, SMC law and guidance laws are array-agnostic, see
:mod:`ship_common.xp`; both paths have a vectorised ``query_batch``). The waypoint manager's
checks run as in ``run_batch`` (:class:`FleetChecks`: the current observer, the heading-loop
counter and the confirmed feasibility verdict, with the functions of
:mod:`waypoint_manager.mission_check` on arrays). Runs end at different times, where and why
``run_batch`` ends them (completed, off the path, infeasible, diverged, time limit: the same
``reason`` and ``reason_kind``); an ended run is recorded up to that step and dropped from the
arrays. A step on arrays costs about the same
for 2 runs as for 200 (numpy's per-call overhead), so when ``scalar_tail`` runs or fewer are
left, each goes on alone with floats through :func:`ship_mission.closed_loop.run_loop` (the same
step): the few long runs at the end of a chunk cost what they cost in run_batch.

The result is one :class:`ship_mission.closed_loop.TimeSeries` per run, equal to run_batch's to
rounding (tested to 1e-9 on the paper scenarios).
"""

import copy
import dataclasses
from typing import Any, Callable, Sequence

import numpy as np

from heading_autopilot.smc import AutopilotState
from ship_common.angles import wrap_to_pi
from ship_common.timeutil import seconds_to_ns, split_ns, to_seconds
from ship_mission.closed_loop import control_step, ControlState, diverged_reason, run_loop
from ship_mission.suite_config import SuiteConfig, time_limit_reason
from ship_mission.time_series import (COLUMNS, COMPLETED, DIVERGED, INFEASIBLE, OFF_PATH,
                                      TIME_LIMIT, TimeSeries)
from ship_sim.esso_osaka import GovernorState, ShipState
from ship_sim.plants import make_plant
from vf_guidance.guidance import initial_guidance_state
from waypoint_manager.current_observer import current_residual, observer_gain, ObserverState
from waypoint_manager.mission_check import (along_track_speed, CheckState, confirm_infeasible,
                                            judge_leg, leg_directions, loop_step, LoopState,
                                            upstream_distance)
from waypoint_manager.path import (batch_path_state, leg_end_masks, make_path, passed_off_reason,
                                   Path)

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


def _gather(segments: list[tuple[np.ndarray, list[list[np.ndarray]]]],
            tails: dict[int, np.ndarray], n: int, n_cols: int) -> list[np.ndarray]:
    """Return each run's samples, (steps, columns), from the fleet's segments and tails."""
    parts: list[list[np.ndarray]] = [[] for _ in range(n)]
    for idx, seg in segments:
        block = np.stack([np.stack(rec) for rec in seg], axis=-1)    # (steps, runs, cols)
        for j, i in enumerate(idx):
            parts[i].append(block[:, j, :])
    for i, rows in tails.items():
        parts[i].append(rows)
    return [np.concatenate(p) if p else np.zeros((0, n_cols)) for p in parts]


def _off_path_reason(path: Path, leg: int, x: float, y: float) -> str:
    """Return the single-ship query's failure sentence for a batch run that failed on ``leg``."""
    if hasattr(path, 'unit'):        # straight legs: the end of the leg it failed on
        (ex, ey), (ux, uy), waypoint = path.wps[leg + 1], path.unit[leg], leg + 2
    else:                            # the spline: its last waypoint
        (ex, ey), (ux, uy), waypoint = path.wps[-1], path.end_unit, len(path.wps)
    off = leg_end_masks(x - float(ex), y - float(ey), float(ux), float(uy), path.radius)[2]
    return passed_off_reason(waypoint, off)


class FleetChecks:
    """
    The waypoint manager's checks (:func:`waypoint_manager.mission_check.mission_check`) on arrays.

    One element per active run; the runs share the clock (the fleet's steps), so the observer's
    first measurement and its gain are shared. :meth:`step` returns the confirmed-infeasible
    mask; :meth:`reason` the run's sentence, as run_batch words it.
    """

    def __init__(self, cfg: SuiteConfig, n: int) -> None:
        self.op, self.cp = cfg.observer, cfg.checks
        self.gammas = leg_directions(cfg.waypoints.waypoints())
        self.gam = np.array(self.gammas)[:, None]            # (legs, 1)
        self.leg_ids = np.arange(len(self.gammas))[:, None]
        z = np.zeros(n)
        self.v_n, self.v_e, self.u_w = z, z.copy(), np.full(n, np.nan)
        self.t_first: float | None = None
        self.t: float | None = None
        self.leg_prev, self.psi_prev = np.full(n, -1, dtype=np.int64), np.full(n, np.nan)
        self.turned, self.loops = z.copy(), np.zeros(n, dtype=np.int64)
        self.leg_loops = np.zeros(n, dtype=np.int64)
        self.since = np.full(n, np.nan)
        self.worst = np.zeros(n, dtype=np.int64)

    def step(self, t: float, leg: np.ndarray, u: np.ndarray, v: np.ndarray, psi: np.ndarray,
             u_water: np.ndarray) -> np.ndarray:
        """One check of every run at t [s]; return the runs judged infeasible (confirmed)."""
        if self.t is None:
            self.v_n, self.v_e, self.u_w = np.zeros(len(u)), np.zeros(len(u)), u_water.copy()
            self.t_first = t
        else:
            rn, re = current_residual(u, v, psi, u_water)
            alpha = observer_gain(t - self.t, self.op.current_time_constant)
            self.v_n = self.v_n + alpha * (rn - self.v_n)
            self.v_e = self.v_e + alpha * (re - self.v_e)
            self.u_w = self.u_w + alpha * (u_water - self.u_w)
        self.t = t
        self.turned, self.loops, self.leg_loops = loop_step(
            self.leg_prev, self.psi_prev, self.turned, self.loops, self.leg_loops, leg, psi)
        self.leg_prev, self.psi_prev = leg, psi
        assert self.t_first is not None
        if not self.cp.check_feasibility or t - self.t_first < self.cp.feasibility_settle_time:
            return np.zeros(len(u), dtype=bool)
        start = np.clip(leg, 0, len(self.gammas) - 1)
        dist = np.where(self.leg_ids >= start, upstream_distance(self.gam, self.v_n, self.v_e),
                        np.inf)
        self.worst = np.argmin(dist, axis=0)
        speed = along_track_speed(self.u_w, self.v_n, self.v_e, self.gam[self.worst, 0])[0]
        self.since, confirmed = confirm_infeasible(
            self.since, t, ~(speed >= self.cp.min_progress_speed),
            self.cp.feasibility_confirm_time)
        return confirmed

    def take(self, keep: np.ndarray) -> None:
        """Keep the runs ``keep`` (a mask) of every per-run array."""
        for name in ('v_n', 'v_e', 'u_w', 'leg_prev', 'psi_prev', 'turned', 'loops',
                     'leg_loops', 'since', 'worst'):
            setattr(self, name, getattr(self, name)[keep])

    def reason(self, j: int) -> str:
        """Return the infeasible verdict of active run j, as run_batch words it."""
        k = int(self.worst[j])
        vn, ve = float(self.v_n[j]), float(self.v_e[j])
        leg = judge_leg(k, self.gammas[k], float(self.u_w[j]), vn, ve, self.cp)
        obs = ObserverState(vn, ve)
        text = leg.describe(obs.speed(), obs.direction(), self.cp.min_progress_speed)
        return 'infeasible %s' % text

    def state(self, j: int) -> CheckState:
        """Return the checks' state of active run j, for the scalar loop to go on with."""
        if self.t is None:
            return CheckState()
        obs = ObserverState(float(self.v_n[j]), float(self.v_e[j]), float(self.u_w[j]), self.t,
                            self.t_first)
        loops = LoopState(int(self.leg_prev[j]), float(self.psi_prev[j]),
                          float(self.turned[j]), int(self.loops[j]), int(self.leg_loops[j]))
        return CheckState(obs, loops, float(self.since[j]))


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
    path = make_path(base.waypoints)
    zeros = np.zeros(n)
    x = ShipState(np.full(n, u0), zeros, zeros.copy(), per['x0'], per['y0'],
                  wrap_to_pi(np.radians(per['psi0_deg'])), zeros.copy())
    cs = ControlState(batch_path_state(n), initial_guidance_state(n), AutopilotState(),
                      GovernorState())
    checks = FleetChecks(base, n)
    # The record: segments of steps between two drops of ended runs, each column a list of
    # one array per step over the segment's active runs (memory: the samples taken, not
    # max_steps x runs), and each tail run's rows.
    segments: list[tuple[np.ndarray, list[list[np.ndarray]]]] = []
    seg: list[list[np.ndarray]] = [[] for _ in columns]
    tails: dict[int, np.ndarray] = {}
    col = [(c, COLUMNS.index(c)) for c in columns]
    end = np.zeros(n, dtype=np.int64)
    kind = [''] * n
    reason = [''] * n
    meta: list[dict[str, Any]] = [{} for _ in range(n)]
    idx = np.arange(n)      # run number of each element of the active arrays
    k = 0
    t_prev = None
    plant = make_plant(base.ship, u0, current=(vc, beta_c))
    gparams = _per_run(base.guidance, {'delta': delta})
    while True:
        if len(idx) <= scalar_tail:
            for j, i in enumerate(idx):
                rows, kind[i], reason[i], cstate = run_loop(
                    cfgs[i], _pick(x, j), _pick(cs, j), limit, k, t_prev, checks.state(j))
                tails[int(i)] = np.array(rows, dtype=float)[:, [ci for _, ci in col]]
                end[i] = k + len(rows) - 1
                assert cstate is not None
                meta[i] = {'heading_loops': cstate.loops.loops,
                           'current_estimate_ned': (cstate.observer.v_n, cstate.observer.v_e)}
            break
        t = to_seconds(*split_ns(k * period_ns))   # as the nodes read their stamps
        dt_k = 0.0 if t_prev is None else t - t_prev
        t_prev = t
        row, reached, x_next, cs = control_step(
            t, dt_k, dt, x, cs, plant, path.query_batch, gparams, base.autopilot)
        for rec, (_, ci) in zip(seg, col):
            v = row[ci]
            rec.append(v if isinstance(v, np.ndarray) else np.full(len(idx), v))
        infeasible = checks.step(t, cs.path.leg, row[4], row[5], x.psi, x.u_r)
        # The ends in run_loop's order: completed, off the path, infeasible, diverged, limit.
        failed = cs.path.failure & ~reached      # a leg end passed off the path
        infeasible &= ~reached & ~failed
        finite = np.isfinite(x_next.u_r + x_next.v_r + x_next.r + x_next.x + x_next.y
                             + x_next.psi + x_next.delta)
        diverged = ~finite & ~reached & ~failed & ~infeasible
        done = reached | failed | infeasible | diverged | (t >= limit)
        if done.any():
            segments.append((idx, seg))
            seg = [[] for _ in columns]
            for j in np.flatnonzero(done):
                i = idx[j]
                end[i] = k
                if reached[j]:
                    kind[i] = COMPLETED
                elif failed[j]:
                    kind[i] = OFF_PATH
                    reason[i] = _off_path_reason(path, int(cs.path.leg[j]), float(x.x[j]),
                                                 float(x.y[j]))
                elif infeasible[j]:
                    kind[i], reason[i] = INFEASIBLE, checks.reason(j)
                elif diverged[j]:
                    kind[i], reason[i] = DIVERGED, diverged_reason(t)
                else:
                    kind[i], reason[i] = TIME_LIMIT, time_limit_reason(limit)
                meta[i] = {'heading_loops': int(checks.loops[j]),
                           'current_estimate_ned': (float(checks.v_n[j]),
                                                    float(checks.v_e[j]))}
            keep = ~done
            if not keep.any():
                break
            x_next, cs = _take((x_next, cs), keep)
            checks.take(keep)
            idx, vc, beta_c, delta = idx[keep], vc[keep], beta_c[keep], delta[keep]
            plant = make_plant(base.ship, u0, current=(vc, beta_c))
            gparams = _per_run(base.guidance, {'delta': delta})
        x = x_next
        k += 1
    if seg[0]:
        segments.append((idx, seg))
    data = _gather(segments, tails, n, len(columns))
    period = period_ns * 1e-9
    return [TimeSeries({c: data[i][:, m] for m, c in enumerate(columns)},
                       kind[i] == COMPLETED, to_seconds(*split_ns(int(end[i]) * period_ns)),
                       {'scenario': cfgs[i].name, 'title': cfgs[i].mission.title,
                        'guidance_law': cfgs[i].guidance.guidance_law,
                        'control_period': period, **meta[i]},
                       reason[i], kind[i])
            for i in range(n)]
