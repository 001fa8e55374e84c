"""
The fleet compiled with JAX: :func:`ship_mission.fleet.run_fleet`'s runs, K steps per call.

The same core functions as ``run_batch`` and the numpy fleet: each control step is
:func:`ship_mission.closed_loop.control_step` and :func:`ship_mission.fleet.check_step`, traced
on JAX arrays (:data:`JAX`, the third namespace of :mod:`ship_common.xp`, registered here) and
compiled by ``jax.jit``; ``lax.scan`` runs ``steps_per_call`` control steps per call. Shapes are
fixed: a run that ends is frozen by masks (its state no longer changes) instead of dropped, and
its end step and kind are recorded where ``run_batch`` decides them (completed, off the path,
confirmed infeasible, diverged, time limit, in that order). Between calls, once the runs still
going fit a batch :data:`REPACK` times smaller, they are re-packed into it (batch sizes are
powers of two, padded with frozen copies, so few compiles); the compiled functions are cached
in the process per batch key, columns and size, and on disk by JAX (:func:`cache_dir`).

The clock is the host's: t_k, dt_k = t_k - t_{k-1}, the observer gain of dt_k and whether the
feasibility check judges at t_k are computed on the host as run_batch computes them and fed to
the scan, so every decision sees the same numbers. The reason sentences are formed on the host
from the frozen state of each ended run. float64 throughout (``jax_enable_x64``).
"""

import functools
import math
import os
from typing import Any, Sequence

import numpy as np

try:                                    # optional: the numpy fleet runs without it
    import jax
    import jax.numpy as jnp
    from jax import lax
except ImportError:                     # pragma: no cover - depends on the machine
    jax = None

from heading_autopilot.smc import AutopilotState, ReferenceState
from ship_common.angles import wrap_to_pi
from ship_common.timeutil import seconds_to_ns, split_ns, to_seconds
from ship_common.xp import Ops, register
from ship_mission.closed_loop import control_step, ControlState, diverged_reason
from ship_mission.fleet import (check_fleet, check_step, CheckArrays, infeasible_reason,
                                initial_checks, per_run_arrays, PerRunParams)
from ship_mission.suite_config import SuiteConfig, time_limit_reason
from ship_mission.time_series import (COLUMNS, COMPLETED, DIVERGED, INFEASIBLE, OFF_PATH,
                                      TIME_LIMIT, TimeSeries)
from ship_sim.esso_osaka import GovernorState, ShipState
from ship_sim.plants import make_plant
from vf_guidance.guidance import initial_guidance_state, is_plugin_law
from waypoint_manager.current_observer import observer_gain
from waypoint_manager.mission_check import leg_directions
from waypoint_manager.path import batch_path_state, make_path

#: Control steps per compiled call (lax.scan length): measured, docs/fast_lab.md (Speed).
STEPS_PER_CALL = 256
#: Between calls, the runs still going are re-packed into a batch this many times smaller
#: (or more): batch sizes are powers of two, and each size is compiled once.
REPACK = 8
#: Kind codes recorded in the scan, in run_batch's order of the checks (0: still going).
KINDS = ('', COMPLETED, OFF_PATH, INFEASIBLE, DIVERGED, TIME_LIMIT)

JAX: Ops | None = None


def available() -> bool:
    """Return whether JAX is installed (the compiled fleet can run)."""
    return jax is not None


def warm_up() -> bool:
    """Import and set up JAX in this process (e.g. each Dask worker at the cluster's start)."""
    if jax is None:
        return False
    _setup()
    jnp.zeros(1).block_until_ready()      # the backend's start
    return True


def cache_dir() -> str:
    """
    Return the folder of JAX's persistent compilation cache ('' for none).

    ``SHIP_JAX_CACHE`` names it ('' turns the cache off); the default is
    ``$XDG_CACHE_HOME/vf-path-following/jax`` (``~/.cache`` without XDG_CACHE_HOME).
    """
    if 'SHIP_JAX_CACHE' in os.environ:
        return os.environ['SHIP_JAX_CACHE']
    root = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return os.path.join(root, 'vf-path-following', 'jax')


def _setup() -> Ops:
    """Enable float64, register the JAX namespace and the state types as pytrees (once)."""
    global JAX
    if JAX is not None:
        return JAX
    if jax is None:
        raise RuntimeError('compiled fleet: jax is not installed')
    jax.config.update('jax_enable_x64', True)
    cache = cache_dir()
    if cache:       # compiled functions kept on disk: a later process loads them (no compile)
        jax.config.update('jax_compilation_cache_dir', cache)
        jax.config.update('jax_persistent_cache_min_compile_time_secs', 0.0)

    def clip(a: Any, lo: Any, hi: Any) -> Any:
        return jnp.minimum(jnp.maximum(a, lo), hi)

    def take(table: Any, index: Any) -> Any:
        return jnp.asarray(table)[index]

    def while_loop(cond: Any, body: Any, state: Any) -> Any:
        return lax.while_loop(cond, body, jax.tree.map(jnp.asarray, state))

    def scan(body: Any, carry: Any, xs: Any) -> Any:
        return lax.scan(body, carry, xs)

    def repeat(fn: Any, n: int, state: Any) -> Any:
        return lax.fori_loop(0, n, lambda _, s: fn(s), state)

    ns = Ops('jax', traced=True, take=take, while_loop=while_loop, scan=scan, repeat=repeat,
             asarray=jnp.asarray,
             searchsorted=jnp.searchsorted, argmin=jnp.argmin, ceil=jnp.ceil, abs=jnp.abs,
             where=jnp.where, clip=clip, minimum=jnp.minimum, maximum=jnp.maximum,
             stack=jnp.stack, wrap_to_pi=wrap_to_pi, isnan=jnp.isnan,
             nan_to_num=jnp.nan_to_num, sqrt=jnp.sqrt, sin=jnp.sin, cos=jnp.cos,
             tanh=jnp.tanh, atan=jnp.arctan, atan2=jnp.arctan2, exp=jnp.exp, log=jnp.log,
             hypot=jnp.hypot, copysign=jnp.copysign)
    # The controllers' states (PathState, AutopilotState, ReferenceState, GovernorState) are
    # named tuples: pytrees of JAX as they are, no registration.
    register(ns, (jax.Array,))
    JAX = ns
    return ns


class _Static:
    """What one batch key fixes: the plant's, path's and laws' parameters, the clock."""

    def __init__(self, base: SuiteConfig, columns: Sequence[str], limit: float) -> None:
        self.base = base
        self.path = make_path(base.waypoints)
        self.gammas = leg_directions(base.waypoints.waypoints())
        self.gam = np.array(self.gammas)[:, None]
        self.leg_ids = np.arange(len(self.gammas))[:, None]
        self.cols = [COLUMNS.index(c) for c in columns]
        self.period_ns = seconds_to_ns(base.mission.control_period)
        self.dt = self.period_ns * 1e-9
        self.limit = limit


def _step(st: _Static, params: tuple, carry: tuple, xs: tuple) -> tuple[tuple, Any]:
    """One control step of every run (traced): control_step, check_step, the ends, masks."""
    base = st.base
    vc, beta_c, delta = params
    x, cs, chk, alive, end, kind = carry
    k, t, dt_k, alpha, first, judge = xs
    plant = make_plant(base.ship, base.ship.u0, current=(vc, beta_c))
    gparams = PerRunParams(base.guidance, delta=delta)
    row, reached, x_next, cs_new = control_step(t, dt_k, st.dt, x, cs, plant,
                                                st.path.query, gparams, base.autopilot)
    chk_new, infeasible = check_step(chk, first, alpha, judge, t, cs_new.path.leg, row[4],
                                     row[5], x.psi, x.u_r, st.gam, st.leg_ids, base.checks)
    failed = cs_new.path.failure & ~reached
    infeasible = infeasible & ~reached & ~failed
    finite = jnp.isfinite(x_next.u_r + x_next.v_r + x_next.r + x_next.x + x_next.y
                          + x_next.psi + x_next.delta)
    diverged = ~finite & ~reached & ~failed & ~infeasible
    done = reached | failed | infeasible | diverged | (t >= st.limit)
    code = jnp.where(reached, 1, jnp.where(failed, 2, jnp.where(infeasible, 3, jnp.where(
        diverged, 4, 5))))
    ending = alive & done
    end = jnp.where(ending, k, end)
    kind = jnp.where(ending, code, kind)
    going = alive & ~done

    def keep(mask: Any, new: Any, old: Any) -> Any:
        return jax.tree.map(lambda a, b: jnp.where(mask, a, b).astype(b.dtype), new, old)

    # An ended run keeps the plant state of its last step and the controllers' and checks'
    # states after it: the host reads its reason from them.
    x = keep(going, x_next, x)
    cs = keep(alive, cs_new, cs)
    chk = keep(alive, chk_new, chk)
    n = alive.shape[0]
    rec = jnp.stack([jnp.broadcast_to(jnp.asarray(row[c], dtype=jnp.float64), (n,))
                     for c in st.cols])
    return (x, cs, chk, going, end, kind), rec


#: The jitted functions of this process, by (batch key, checks, columns, limit, steps).
_CACHE: dict[tuple, tuple[Any, _Static]] = {}


def _compiled(key: tuple, columns: tuple[str, ...], limit: float, steps: int,
              base: SuiteConfig) -> tuple[Any, _Static]:
    """Return the jitted K-step function of a batch key (jit compiles once per batch size)."""
    full = (key, columns, limit, steps)
    if full not in _CACHE:
        st = _Static(base, columns, limit)

        def run(params: tuple, carry: tuple, xs: tuple) -> tuple[tuple, Any]:
            carry, rec = lax.scan(functools.partial(_step, st, params), carry, xs,
                                  length=steps)
            return carry, jnp.transpose(rec, (2, 0, 1))    # (runs, steps, columns)

        _CACHE[full] = (jax.jit(run), st)
    return _CACHE[full]


def _clock(st: _Static, n_steps: int, op_tau: float, settle: float, check: bool
           ) -> tuple[np.ndarray, ...]:
    """Per-step host values: (k, t, dt_k, observer gain, first, judge), as run_batch's."""
    t = np.array([to_seconds(*split_ns(k * st.period_ns)) for k in range(n_steps)])
    dt_k = np.concatenate(([0.0], t[1:] - t[:-1]))
    alpha = np.array([0.0] + [observer_gain(float(d), op_tau) for d in dt_k[1:]])
    first = np.arange(n_steps) == 0
    judge = np.array([check and not float(tk) - float(t[0]) < settle for tk in t])
    return np.arange(n_steps, dtype=np.int64), t, dt_k, alpha, first, judge


def _bucket(n: int) -> int:
    """Return the batch size for n runs: the smallest power of two >= n, at least 8."""
    return max(8, 1 << max(n - 1, 0).bit_length())


def run_fleet_compiled(cfgs: Sequence[SuiteConfig], columns: Sequence[str] = COLUMNS,
                       time_limit: float | None = None,
                       steps_per_call: int = STEPS_PER_CALL) -> list[TimeSeries]:
    """
    :func:`ship_mission.fleet.run_fleet` compiled: the same series, reasons and kinds.

    :param cfgs: the runs' configurations (they may differ only in
        :data:`ship_mission.fleet.PER_RUN`)
    :param columns: the columns to record
    :param time_limit: in place of the configurations' own (shared) time limit [s]
    :param steps_per_call: control steps per compiled call
    :raises ValueError: as run_fleet does, for an autopilot wave filter, and for a plugin
        guidance law that JAX cannot trace (one written with ``math``)
    :raises RuntimeError: JAX is not installed
    """
    _setup()
    if not cfgs:
        return []
    base = cfgs[0]
    key = check_fleet(cfgs, columns)
    if base.autopilot.wave_filter != 'none':
        raise ValueError('compiled fleet: the wave filter is not compiled; use run_fleet')
    columns = tuple(columns)
    limit = base.mission.time_limit if time_limit is None else time_limit
    fn, st = _compiled((key, base.observer, base.checks), columns, float(limit),
                       steps_per_call, base)
    # Steps to the time limit: every run has ended by the first step with t >= limit.
    n_steps = 0
    while to_seconds(*split_ns(n_steps * st.period_ns)) < limit:
        n_steps += 1
    n_steps += 1
    calls = int(math.ceil(n_steps / steps_per_call))
    clock = _clock(st, calls * steps_per_call, base.observer.current_time_constant,
                   base.checks.feasibility_settle_time, base.checks.check_feasibility)

    n = len(cfgs)
    per, delta, vc, beta_c = per_run_arrays(cfgs)
    u0 = base.ship.u0
    zeros = np.zeros(n)
    psi0 = wrap_to_pi(np.radians(per['psi0_deg']))
    x = ShipState(np.full(n, u0), zeros, zeros.copy(), per['x0'], per['y0'], psi0,
                  zeros.copy())
    # The autopilot's state after a first step at dt = 0: the filter started at the measured
    # heading and yaw rate (autopilot_step), z = 0; the traced step keeps both at dt = 0.
    cs = ControlState(batch_path_state(n), initial_guidance_state(n),
                      AutopilotState(zeros.copy(), ReferenceState(wrap_to_pi(psi0),
                                                                  zeros.copy(), zeros.copy())),
                      GovernorState(zeros.copy()))
    carry_np = (x, cs, initial_checks(n), np.ones(n, dtype=bool), np.zeros(n, dtype=np.int64),
                np.zeros(n, dtype=np.int64))
    runs = np.arange(n)                 # run of each batch element (padding: a copy, frozen)
    size = _bucket(n)
    carry, runs, params = _pack(carry_np, runs, (vc, beta_c, delta), np.arange(n), size)
    blocks: list[list[np.ndarray]] = [[] for _ in range(n)]
    final: dict[int, tuple] = {}
    for call in range(calls):
        sl = slice(call * steps_per_call, (call + 1) * steps_per_call)
        xs = tuple(jnp.asarray(a[sl]) for a in clock)
        alive_before = np.asarray(carry[3])
        carry, rec = _call(fn, params, carry, xs, base.guidance.guidance_law)
        rec = np.asarray(rec)                       # (batch, steps, columns)
        host = jax.tree.map(np.asarray, carry)
        alive, end = host[3], host[4]
        k0 = call * steps_per_call
        for j in np.flatnonzero(alive_before):
            i = int(runs[j])
            if i in final:
                continue
            m = steps_per_call if alive[j] else int(end[j]) - k0 + 1
            blocks[i].append(rec[j, :m])
            if not alive[j]:
                final[i] = _pick(host, j)
        if not alive.any():
            break
        going = np.flatnonzero(alive)
        new_size = _bucket(len(going))
        if new_size * REPACK <= size:
            size = new_size
            carry, runs, params = _pack(host, runs, params, going, size)
    period = st.dt
    out = []
    for i, cfg in enumerate(cfgs):
        xf, csf, chk, _, end_k, code = final[i]
        kind = KINDS[int(code)]
        reason = ''
        if kind == OFF_PATH:
            reason = st.path.off_path_reason(int(csf.path.leg), float(xf.x), float(xf.y))
        elif kind == INFEASIBLE:
            reason = infeasible_reason(st.gammas, base.checks, int(chk.worst),
                                       float(chk.v_n), float(chk.v_e), float(chk.u_w))
        elif kind == DIVERGED:
            reason = diverged_reason(to_seconds(*split_ns(int(end_k) * st.period_ns)))
        elif kind == TIME_LIMIT:
            reason = time_limit_reason(limit)
        data = np.concatenate(blocks[i]) if blocks[i] else np.zeros((0, len(columns)))
        out.append(TimeSeries(
            {c: data[:, m] for m, c in enumerate(columns)}, kind == COMPLETED,
            to_seconds(*split_ns(int(end_k) * st.period_ns)),
            {'scenario': cfg.name, 'title': cfg.mission.title,
             'guidance_law': cfg.guidance.guidance_law, 'control_period': period,
             'heading_loops': int(chk.loops),
             'current_estimate_ned': (float(chk.v_n), float(chk.v_e))},
            reason, kind))
    return out


def _call(fn: Any, params: tuple, carry: tuple, xs: tuple, law: str) -> tuple:
    """Call the compiled function; a plugin law that JAX cannot trace is refused by name."""
    try:
        return fn(params, carry, xs)
    except (TypeError, jax.errors.JAXTypeError) as exc:
        if not is_plugin_law(law):
            raise
        raise ValueError('compiled fleet: the guidance law %r (a plugin) cannot be traced by '
                         'JAX (%s: %s); write it with ship_common.xp.ops of its inputs, or '
                         'use run_fleet or run_batch'
                         % (law, type(exc).__name__, str(exc).splitlines()[0])) from None


def _pick(host: tuple, j: int) -> tuple:
    """Return element j of every per-run array of a host copy of the carry."""
    return jax.tree.map(lambda a: a[j], host)


def _pack(carry: tuple, runs: np.ndarray, params: tuple, keep: np.ndarray, size: int
          ) -> tuple[tuple, np.ndarray, tuple]:
    """
    Keep the elements ``keep`` of the carry and pad to ``size`` (JAX arrays on the device).

    The padding repeats the first kept run, frozen (not alive): it records nothing.
    """
    pad = size - len(keep)
    idx = np.concatenate((keep, np.full(pad, keep[0], dtype=keep.dtype)))
    carry = jax.tree.map(lambda a: np.asarray(a)[idx], carry)
    alive = carry[3].copy()
    alive[len(keep):] = False
    carry = carry[:3] + (alive,) + carry[4:]
    params = tuple(np.asarray(p)[idx] for p in params)
    return (jax.tree.map(jnp.asarray, carry), runs[idx],
            tuple(jnp.asarray(p) for p in params))


__all__ = ['REPACK', 'CheckArrays', 'STEPS_PER_CALL', 'available', 'run_fleet_compiled']
