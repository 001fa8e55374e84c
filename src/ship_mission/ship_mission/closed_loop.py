"""
In-process closed loop: the four cores chained without ROS (``batch_run --scenarios NAME``).

Each control step does what the nodes do over DDS, in the same order and with the same
functions: the plant state at t_k is measured (velocity over ground), the waypoint manager
projects it (eqs. 5-7), the guidance gives psi_d (eqs. 6, 13, 43), the autopilot filters it and
computes the rudder (eqs. 21-24), the governor sets the shaft speed, and the plant is
integrated to t_{k+1}. The waypoint manager's checks run on the same measurements (current
observer fed with the plant's u_r as the log would, feasibility of the remaining legs, heading
loops): the run ends, as ``run_mission`` does, when the mission completes, fails (a leg end
passed off the path) or a leg is judged infeasible, with the reason in ``TimeSeries.reason``
and its kind (:data:`ship_mission.time_series.REASON_KINDS`) in ``TimeSeries.reason_kind``.
With sensors or waves on (``ship_sim`` keys of :mod:`ship_sim.sensors` and
:mod:`ship_sim.waves`), each state is measured by :func:`ship_sim.sensors.observe` with the
draws of the scenario's ``seed``, as the sim node does before it publishes /odom: the
controllers and the checks see the measurement, the series keeps the truth beside it.
The result is a table of time series (:class:`TimeSeries`) with the
columns of :data:`COLUMNS`, the same table :func:`ship_lab.replay.load_series`
reads out of a bag.
"""

import argparse
import json
import math
import sys
import time
from typing import Any, Callable, NamedTuple

import numpy as np

from heading_autopilot.smc import AutopilotParams, AutopilotState, autopilot_step
from ship_common import cli
from ship_common.interrupts import interruptible
from ship_common.timeutil import seconds_to_ns, split_ns, to_seconds
from ship_common.xp import new_tuple
from ship_mission.suite_config import (load_config, OFF_PATH_REASON, SuiteConfig,
                                       time_limit_reason)
from ship_mission.time_series import (COLUMNS, COMPLETED, DIVERGED, INFEASIBLE, OFF_PATH,
                                      TIME_LIMIT, TimeSeries)
from ship_sim.esso_osaka import advance, EssoOsaka, GovernorState, initial_state, ShipState
from ship_sim.plants import make_plant
from ship_sim.sensors import Measured, SeaModel, SeaSampler
from vf_guidance.guidance import (cross_track_error, guidance, GuidanceOutput,
                                  GuidanceParams, GuidanceState, initial_guidance_state)
from waypoint_manager import mission_check as checks
from waypoint_manager.mission_check import CheckState, leg_directions, mission_check
from waypoint_manager.path import make_path, PathReference, PathState


#: Columns of the measured surge, sway and heading in a row (what the checks read).
U_M, V_M, PSI_M = (COLUMNS.index(c) for c in ('u_m', 'v_m', 'psi_m'))

#: A path's query: (north [m], east [m], state) -> (reference, new state); floats or arrays.
PathQuery = Callable[[Any, Any, PathState], tuple[PathReference, PathState]]


class ControlState(NamedTuple):
    """The controllers' states between two control steps (floats, or arrays over runs)."""

    path: PathState
    guidance: GuidanceState
    autopilot: AutopilotState
    governor: GovernorState


def guide_step(x: Any, y: Any, u: Any, v: Any, dt: Any, pstate: PathState,
               gstate: GuidanceState, query: PathQuery, gparams: GuidanceParams,
               psi: Any = math.nan, r: Any = math.nan
               ) -> tuple[PathReference, GuidanceOutput, PathState, GuidanceState]:
    """
    Run the waypoint manager and the guidance on one measurement (one /odom).

    The path is queried at the ship's position (theta*, x_p, y_p, gamma_p: eqs. 5-7) and the
    guidance law evaluated on it (y_e eq. 6, psi_d eqs. 13, 43 or another law). Floats or
    arrays, both with ``path.query``.

    :param x: ship north [m]
    :param y: ship east [m]
    :param u: surge speed over ground [m/s]
    :param v: sway speed over ground [m/s], positive to starboard
    :param dt: time since the guidance's previous measurement [s], 0 on the first
    :param psi: measured heading [rad] and
    :param r: measured yaw rate [rad/s], for the laws that use them (NaN: not measured)
    :returns: (path reference, guidance output, new path state, new guidance state)
    """
    ref, pstate = query(x, y, pstate)
    g, gstate = guidance(x, y, u, v, ref.x_p, ref.y_p, ref.gamma_p, gstate, gparams, dt, psi,
                         r)
    return ref, g, pstate, gstate


def control_step(t: float, dt_k: float, dt: float, x: ShipState, cs: ControlState,
                 plant: EssoOsaka, query: PathQuery, gparams: GuidanceParams,
                 aparams: AutopilotParams, obs: Measured | None = None
                 ) -> tuple[tuple, Any, ShipState, ControlState]:
    """
    One control step of the suite at time t [s]: what the four nodes do for one /odom.

    The plant state is measured (velocity over ground), the path is queried and the guidance
    gives psi_d (:func:`guide_step`), the autopilot filters it and computes the rudder (eqs.
    21-24), and the governor and the plant advance to t + dt
    (:func:`ship_sim.esso_osaka.advance`). One ship (floats, ``query`` = ``path.query``) or
    many (arrays, ``path.query`` too) with the same code.

    :param dt_k: time since the previous step [s], 0 on the first
    :param dt: control period [s] (the governor's and the plant's step)
    :param obs: what the sensors deliver at t and the true motion
        (:func:`ship_sim.sensors.observe` on this state; one ship), None for exact sensors
    :returns: (the row of :data:`COLUMNS` at t, mission complete, the plant state at t + dt,
        the new controller states)
    """
    # The true and the measured motion (x, y, psi, u, v, r) as locals: exact sensors
    # measure the truth. The named tuples are unpacked (one operation, not one look-up a field).
    u_r, _, _, xn, ye, psi, delta = x
    if obs is None:
        u, v = plant.over_ground(x)
        tx, ty, tpsi, tu, tv, tr = mx, my, mpsi, mu, mv, mr = xn, ye, psi, u, v, x.r
    else:
        tx, ty, tpsi, tu, tv, tr = obs.truth
        mx, my, mpsi, mu, mv, mr = obs.meas
    p_path, p_guid, p_auto, p_gov = cs
    ref, g, pstate, lstate = guide_step(mx, my, mu, mv, dt_k, p_path, p_guid, query, gparams,
                                        mpsi, mr)
    y_e, _, chi_d, beta, psi_d = g
    out, astate = autopilot_step(p_auto, mpsi, mr, psi_d, dt_k, aparams)
    delta_c, _, s, _, _, _, saturated = out
    x_next, gstate, n = advance(plant, x, p_gov, delta_c, dt)
    x_p, y_p, gamma_p, leg, theta, progress, complete, _, _ = ref
    y_e_true = y_e if obs is None else cross_track_error(tx, ty, x_p, y_p, gamma_p)
    row = (t, tx, ty, tpsi, tu, tv, tr, delta_c, delta, y_e, chi_d, psi_d, beta, leg, theta,
           progress, u_r, n, s, saturated, mx, my, mpsi, mu, mv, mr, y_e_true)
    return row, complete, x_next, new_tuple(ControlState, (pstate, lstate, astate, gstate))


def sea_run(cfg: SuiteConfig) -> SeaSampler | None:
    """Return a scenario's sensors and sea, None when its sensors are exact and sea calm."""
    model = SeaModel(cfg.sensors, cfg.waves, seconds_to_ns(cfg.mission.control_period) * 1e-9)
    return SeaSampler(model, cfg.sensors.seed) if model.active else None


def diverged_reason(t: float) -> str:
    """Why a run ended when its plant state became NaN or infinite at t [s]."""
    return 'the plant state became NaN or infinite at %.1f s' % t


def arithmetic_failure(exc: Exception) -> bool:
    """Tell whether ``exc`` is the math module giving up on a value (an overflow, inf, NaN)."""
    return isinstance(exc, OverflowError) or str(exc) in ('math domain error',
                                                          'math range error')


def run_loop(cfg: SuiteConfig, x: ShipState, cs: ControlState, limit: float, k: int = 0,
             t_prev: float | None = None, check: CheckState | None = None,
             sea: SeaSampler | None = None
             ) -> tuple[list[tuple], str, str, CheckState | None]:
    """
    Step one ship's closed loop from control step k until it ends.

    The end, in this order at each step: the mission completed; a leg end passed off the path;
    a leg judged infeasible (with checks); the plant state not finite after the step (or so
    large within it that the math module gives up: diverged too, at the step's start); the
    time limit.

    :param x: plant state at step k
    :param cs: controller states after step k - 1
    :param limit: time limit [s]
    :param t_prev: time of step k - 1 [s] (None at k = 0)
    :param check: the waypoint manager's checks (current observer, feasibility, heading
        loops) to run on each step, as the node does, in the state they had after step k - 1;
        None to leave them out
    :param sea: the sensors and waves of the run (:class:`ship_sim.sensors.SeaSampler`, from
        step k on), None when the sensors are exact and the sea calm
    :returns: the rows of :data:`COLUMNS` from step k on, the kind of the end
        (:data:`ship_mission.time_series.REASON_KINDS`), the reason ('' when completed) and
        the checks' state
    """
    plant = make_plant(cfg.ship, cfg.ship.u0)
    query = make_path(cfg.waypoints).query
    period_ns = seconds_to_ns(cfg.mission.control_period)
    dt = period_ns * 1e-9
    gammas = leg_directions(cfg.waypoints.waypoints())
    rows: list[tuple] = []
    isfinite = math.isfinite
    while True:
        t = to_seconds(*split_ns(k * period_ns))   # as the nodes read their stamps
        dt_k = 0.0 if t_prev is None else t - t_prev
        t_prev = t
        obs = sea.sample(x.x, x.y, x.psi, *plant.over_ground(x), x.r) if sea else None
        try:
            row, complete, x_next, cs = control_step(t, dt_k, dt, x, cs, plant, query,
                                                     cfg.guidance, cfg.autopilot, obs)
        except (ValueError, OverflowError) as exc:
            if not arithmetic_failure(exc):
                raise
            # The state blew up inside the step (an RK4 stage reached inf: math.cos(inf)).
            return rows, DIVERGED, diverged_reason(t), check
        rows.append(row)
        infeasible = False
        if check is not None:
            # What the waypoint manager reads: /odom (measured) and the log (u_r).
            report, check = mission_check(check, t, cs.path.leg, row[U_M], row[V_M],
                                          row[PSI_M], x.u_r, gammas, cfg.observer, cfg.checks)
            infeasible = report.verdict == checks.INFEASIBLE
        if complete:
            return rows, COMPLETED, '', check
        if cs.path.failure:     # the reason text, or True from a batch state (fleet's tail)
            failure = cs.path.failure
            return (rows, OFF_PATH, (failure if isinstance(failure, str) else OFF_PATH_REASON),
                    check)
        if infeasible:
            return rows, INFEASIBLE, 'infeasible %s' % report.message, check
        u_r, v_r, r, xn, ye, psi, delta = x_next
        if not isfinite(u_r + v_r + r + xn + ye + psi + delta):
            return rows, DIVERGED, diverged_reason(t), check
        if t >= limit:
            return rows, TIME_LIMIT, time_limit_reason(limit), check
        x = x_next
        k += 1


def run_batch(cfg: SuiteConfig, time_limit: float | None = None) -> TimeSeries:
    """Run a scenario to completion (or the time limit) in-process; return its time series."""
    limit = cfg.mission.time_limit if time_limit is None else time_limit
    cs = ControlState(PathState(), initial_guidance_state(), AutopilotState(), GovernorState())
    rows, kind, reason, cstate = run_loop(cfg, initial_state(cfg.ship), cs, limit,
                                          check=CheckState(), sea=sea_run(cfg))
    arr = np.array(rows, dtype=float)
    data = {c: arr[:, i] for i, c in enumerate(COLUMNS)}
    assert cstate is not None
    return TimeSeries(data, kind == COMPLETED, float(arr[-1, 0]),
                      {'scenario': cfg.name, 'title': cfg.mission.title,
                       'guidance_law': cfg.guidance.guidance_law,
                       'seed': cfg.sensors.seed,
                       'heading_loops': cstate.loops.loops,
                       'current_estimate_ned': (cstate.observer.v_n, cstate.observer.v_e)},
                      reason, kind)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``batch_run``."""
    ap = argparse.ArgumentParser(prog='batch_run', description=__doc__.splitlines()[1])
    cli.add_scenarios(ap, required=True, positional_alias=True)
    cli.add_json(ap, 'the metrics of all scenarios')
    return ap


@interruptible('batch_run')
def main(argv: list[str] | None = None) -> int:
    """Command line: run scenarios in-process and print their metrics."""
    from ship_mission.metrics import compute_metrics, format_metrics, jsonable
    ap = build_parser()
    args = ap.parse_args(argv)
    cli.check_required(ap, args)
    from ship_common.params import ParameterError
    from ship_common.scenario import ScenarioError
    try:
        cfgs = [load_config(name) for name in args.scenarios]
    except (ScenarioError, ParameterError) as exc:
        print('batch_run: %s' % str(exc).splitlines()[0], file=sys.stderr)
        return 2
    results = {}
    ok = True
    for cfg in cfgs:
        t0 = time.perf_counter()
        ts = run_batch(cfg)
        wall = time.perf_counter() - t0
        m = compute_metrics(ts)
        m['wall_time_s'] = wall
        results[cfg.name] = m
        print('== %s: %s' % (cfg.name, cfg.mission.title))
        print(format_metrics(m))
        if ts.reason:
            print('  FAILED: %s' % ts.reason)
        print('  in-process run: %.2f s wall for %.1f s simulated (%.0fx real time)'
              % (wall, ts.end_time, ts.end_time / wall))
        ok = ok and ts.complete
    if args.json:
        with open(args.json, 'w', encoding='utf-8') as f:
            json.dump(jsonable(results), f, indent=2, sort_keys=True)
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main())
