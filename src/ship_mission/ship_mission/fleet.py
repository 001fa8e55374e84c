"""
Many missions stepped together: the in-process closed loop vectorised over runs (numpy).

:func:`run_fleet` runs scenarios that differ only in the fields of :data:`PER_RUN` (initial
pose, current, Delta) as one batch: every state is a numpy array with one element per run, and
each control step is :func:`ship_mission.closed_loop.control_step`, the step of ``run_batch``, on
arrays (plant, governor, reference filter, SMC law and guidance laws are array-agnostic, see
:mod:`ship_common.xp`; both paths' ``query`` takes arrays). The waypoint manager's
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

import dataclasses
from typing import Any, Callable, NamedTuple, Sequence

import numpy as np

from heading_autopilot.smc import AutopilotState
from ship_common.angles import wrap_to_pi
from ship_common.timeutil import seconds_to_ns, split_ns, to_seconds
from ship_common.xp import ops
from ship_mission.closed_loop import control_step, ControlState, diverged_reason, run_loop
from ship_mission.suite_config import SuiteConfig, time_limit_reason
from ship_mission.time_series import (COLUMNS, COMPLETED, DIVERGED, INFEASIBLE, OFF_PATH,
                                      TIME_LIMIT, TimeSeries)
from ship_sim.esso_osaka import GovernorState, ShipState
from ship_sim.plants import make_plant
from vf_guidance.guidance import initial_guidance_state
from waypoint_manager.current_observer import current_residual, observer_gain, ObserverState
from waypoint_manager.mission_check import (along_track_speed, CheckParams, CheckState,
                                            confirm_infeasible, judge_leg, leg_directions,
                                            loop_step, LoopState, upstream_distance)
from waypoint_manager.path import batch_path_state, make_path

#: Fields that may differ between the runs of one batch, by SuiteConfig section.
PER_RUN: dict[str, tuple[str, ...]] = {
    'ship': ('x0', 'y0', 'psi0_deg', 'current_speed', 'current_direction_deg'),
    'guidance': ('delta',),
}


def _shared(params: Any, names: Sequence[str]) -> tuple:
    """Return the type of ``params`` and its fields but ``names``, as (name, value) pairs."""
    return (type(params).__name__,) + tuple(
        (f.name, getattr(params, f.name)) for f in dataclasses.fields(params)
        if f.name not in names)


def batch_key(cfg: SuiteConfig) -> tuple:
    """
    Return what runs of one batch must share: everything but :data:`PER_RUN` (and the title).

    Two configurations with equal keys can be stepped together by :func:`run_fleet`.
    """
    return (_shared(cfg.mission, ('title',)), _shared(cfg.ship, PER_RUN['ship']),
            cfg.waypoints, _shared(cfg.guidance, PER_RUN['guidance']), cfg.autopilot)


class PerRunParams:
    """
    A batch's parameters: a validated parameter set, with some fields one value per run.

    Reads as the dataclass it holds, attribute by attribute, except the per-run fields, which
    are arrays (numpy or JAX, each element validated when its run's configuration was built).
    The dataclass stays as its types say (floats): the arrays live here.
    """

    def __init__(self, shared: Any, **per_run: Any) -> None:
        self.shared = shared
        self.__dict__.update(per_run)

    def __getattr__(self, name: str) -> Any:
        """Return a shared field (the per-run ones are this object's own attributes)."""
        if name == 'shared':        # not set yet (e.g. a copy being built)
            raise AttributeError(name)
        return getattr(self.shared, name)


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


class CheckArrays(NamedTuple):
    """The waypoint manager's check states of a batch: one element per run (arrays)."""

    v_n: Any           #: current estimate toward north [m/s]
    v_e: Any           #: current estimate toward east [m/s]
    u_w: Any           #: filtered speed through the water [m/s] (NaN before the first)
    leg_prev: Any      #: leg of the previous sample (-1 before the first)
    psi_prev: Any      #: heading of the previous sample [rad]
    turned: Any        #: turning summed on the leg [rad]
    loops: Any         #: heading loops in the mission
    leg_loops: Any     #: heading loops on the current leg
    since: Any         #: time the infeasible verdict began and held [s] (NaN: it does not)
    worst: Any         #: the worst remaining leg (index) at the last judged check


def initial_checks(n: int) -> CheckArrays:
    """Return the check states of n runs before their first measurement (numpy arrays)."""
    z, nan = np.zeros(n), np.full(n, np.nan)
    ints = np.zeros(n, dtype=np.int64)
    return CheckArrays(z, z.copy(), nan, np.full(n, -1, dtype=np.int64), nan.copy(), z.copy(),
                       ints, ints.copy(), nan.copy(), ints.copy())


def check_step(st: CheckArrays, first: Any, alpha: Any, judge: Any, t: Any, leg: Any, u: Any,
               v: Any, psi: Any, u_water: Any, gam: Any, leg_ids: Any, cp: CheckParams
               ) -> tuple[CheckArrays, Any]:
    """
    One check of every run of a batch at t [s] (numpy or JAX arrays): the new states, confirmed.

    What :func:`waypoint_manager.mission_check.mission_check` does for one ship, with its
    functions on arrays: the current observer (alpha = 1 - exp(-dt / tau) of the time since
    the previous check; the first check starts it at zero and the measured speed), the
    heading-loop counter, and, when ``judge`` (feasibility checked and the estimate settled),
    the worst remaining leg (nearest upstream), its along-track speed and the confirm window.

    :param first: this is the first check (a bool, or a traced one)
    :param gam: the leg directions as a (legs, 1) array [rad]; ``leg_ids`` their indices
    :returns: the new states, and the runs whose infeasible verdict is confirmed (a mask)
    """
    xp = ops(u)
    rn, re = current_residual(u, v, psi, u_water)
    v_n = xp.where(first, 0.0 * u, st.v_n + alpha * (rn - st.v_n))
    v_e = xp.where(first, 0.0 * u, st.v_e + alpha * (re - st.v_e))
    u_w = xp.where(first, u_water, st.u_w + alpha * (u_water - st.u_w))
    turned, loops, leg_loops = loop_step(st.leg_prev, st.psi_prev, st.turned, st.loops,
                                         st.leg_loops, leg, psi)
    since, worst = st.since, st.worst
    confirmed = leg != leg   # no run (a mask of the runs' shape)
    if cp.check_feasibility and (xp.traced or judge):
        start = xp.clip(leg, 0, gam.shape[0] - 1)
        dist = xp.where(leg_ids >= start, upstream_distance(gam, v_n, v_e), np.inf)
        new_worst = xp.argmin(dist, axis=0)
        speed = along_track_speed(u_w, v_n, v_e, xp.take(gam[:, 0], new_worst))[0]
        new_since, new_confirmed = confirm_infeasible(
            since, t, ~(speed >= cp.min_progress_speed), cp.feasibility_confirm_time)
        since = xp.where(judge, new_since, since)
        worst = xp.where(judge, new_worst, worst)
        confirmed = new_confirmed & judge
    return CheckArrays(v_n, v_e, u_w, leg, psi, turned, loops, leg_loops, since,
                       worst), confirmed


def infeasible_reason(gammas: Sequence[float], cp: CheckParams, worst: int, v_n: float,
                      v_e: float, u_w: float) -> str:
    """Return a run's infeasible verdict on its worst leg, as run_batch words it."""
    leg = judge_leg(worst, gammas[worst], u_w, v_n, v_e, cp)
    obs = ObserverState(v_n, v_e)
    return 'infeasible %s' % leg.describe(obs.speed(), obs.direction(), cp.min_progress_speed)


class FleetChecks:
    """
    The waypoint manager's checks (:func:`waypoint_manager.mission_check.mission_check`) on arrays.

    One element per active run; the runs share the clock (the fleet's steps), so the observer's
    first measurement and its gain are shared. :meth:`step` returns the confirmed-infeasible
    mask (:func:`check_step`); :meth:`reason` the run's sentence, as run_batch words it.
    """

    def __init__(self, cfg: SuiteConfig, n: int) -> None:
        self.op, self.cp = cfg.observer, cfg.checks
        self.gammas = leg_directions(cfg.waypoints.waypoints())
        self.gam = np.array(self.gammas)[:, None]            # (legs, 1)
        self.leg_ids = np.arange(len(self.gammas))[:, None]
        self.st = initial_checks(n)
        self.t_first: float | None = None
        self.t: float | None = None

    def __getattr__(self, name: str) -> Any:
        """Read a state array (``loops``, ``v_n``, ...) of the active runs."""
        if name in CheckArrays._fields:
            return getattr(self.__dict__['st'], name)
        raise AttributeError(name)

    def step(self, t: float, leg: np.ndarray, u: np.ndarray, v: np.ndarray, psi: np.ndarray,
             u_water: np.ndarray) -> np.ndarray:
        """One check of every run at t [s]; return the runs judged infeasible (confirmed)."""
        first = self.t is None
        alpha = 0.0 if self.t is None else observer_gain(t - self.t,
                                                         self.op.current_time_constant)
        if self.t_first is None:
            self.t_first = t
        self.t = t
        judge = not t - self.t_first < self.cp.feasibility_settle_time
        self.st, confirmed = check_step(self.st, first, alpha, judge, t, leg, u, v, psi,
                                        u_water, self.gam, self.leg_ids, self.cp)
        return confirmed

    def take(self, keep: np.ndarray) -> None:
        """Keep the runs ``keep`` (a mask) of every per-run array."""
        self.st = CheckArrays(*(a[keep] for a in self.st))

    def reason(self, j: int) -> str:
        """Return the infeasible verdict of active run j, as run_batch words it."""
        return infeasible_reason(self.gammas, self.cp, int(self.worst[j]), float(self.v_n[j]),
                                 float(self.v_e[j]), float(self.u_w[j]))

    def state(self, j: int) -> CheckState:
        """Return the checks' state of active run j, for the scalar loop to go on with."""
        if self.t is None:
            return CheckState()
        obs = ObserverState(float(self.v_n[j]), float(self.v_e[j]), float(self.u_w[j]), self.t,
                            self.t_first)
        loops = LoopState(int(self.leg_prev[j]), float(self.psi_prev[j]),
                          float(self.turned[j]), int(self.loops[j]), int(self.leg_loops[j]))
        return CheckState(obs, loops, float(self.since[j]))


def check_fleet(cfgs: Sequence[SuiteConfig], columns: Sequence[str]) -> tuple:
    """
    Refuse runs that cannot be stepped together (both fleets); return their batch key.

    :raises ValueError: configurations that differ beyond :data:`PER_RUN`, sensors or waves on
        (run_batch models them), or an unknown column
    """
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
    return key


def per_run_arrays(cfgs: Sequence[SuiteConfig]) -> tuple[dict[str, np.ndarray], np.ndarray,
                                                         np.ndarray, np.ndarray]:
    """
    Return the runs' :data:`PER_RUN` values as arrays (both fleets).

    :returns: ({ship field: values}, Delta [m], current speed [m/s], current direction
        (toward) [rad])
    """
    per = {f: np.array([getattr(c.ship, f) for c in cfgs], dtype=float)
           for f in PER_RUN['ship']}
    delta = np.array([c.guidance.delta for c in cfgs], dtype=float)
    return per, delta, per['current_speed'], np.radians(per['current_direction_deg'])


#: Runs left in a batch below which each goes on alone (floats): numpy's overhead per
#: operation makes a step on a few runs slower than a few scalar steps.
SCALAR_TAIL = 6


def run_fleet(cfgs: Sequence[SuiteConfig], columns: Sequence[str] = COLUMNS,
              time_limit: float | None = None,
              scalar_tail: int = SCALAR_TAIL,
              on_end: Callable[[int], None] | None = None) -> list[TimeSeries]:
    """
    Run missions that share a :func:`batch_key` together; return their time series in order.

    :param cfgs: the runs' configurations (they may differ only in :data:`PER_RUN`)
    :param columns: the columns to record (a subset of :data:`ship_mission.time_series.COLUMNS`)
    :param time_limit: in place of the configurations' own (shared) time limit [s]
    :param scalar_tail: with this many runs or fewer left, go on one run at a time
    :param on_end: called with the number of runs ended so far, whenever runs end (progress)
    :raises ValueError: for configurations that differ elsewhere, an unknown column, or
        sensors or waves on (run_batch models them)
    """
    if not cfgs:
        return []
    base = cfgs[0]
    check_fleet(cfgs, columns)
    n = len(cfgs)
    per, delta, vc, beta_c = per_run_arrays(cfgs)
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
    gparams = PerRunParams(base.guidance, delta=delta)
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
                if on_end is not None:
                    on_end(n - len(idx) + j + 1)
            break
        t = to_seconds(*split_ns(k * period_ns))   # as the nodes read their stamps
        dt_k = 0.0 if t_prev is None else t - t_prev
        t_prev = t
        row, reached, x_next, cs = control_step(
            t, dt_k, dt, x, cs, plant, path.query, gparams, base.autopilot)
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
                    reason[i] = path.off_path_reason(int(cs.path.leg[j]), float(x.x[j]),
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
            if on_end is not None:
                on_end(n - int(keep.sum()))
            if not keep.any():
                break
            x_next, cs = _take((x_next, cs), keep)
            checks.take(keep)
            idx, vc, beta_c, delta = idx[keep], vc[keep], beta_c[keep], delta[keep]
            plant = make_plant(base.ship, u0, current=(vc, beta_c))
            gparams = PerRunParams(base.guidance, delta=delta)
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
