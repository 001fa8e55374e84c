"""
Honest mission checks (pure; no rclpy): feasibility of the legs in the current, heading loops.

Feasibility (velocity triangle). A ship that holds speed U through the water on a leg of
direction gamma_p, in a current V_c flowing toward beta_c, must crab so that the cross-leg
components cancel: U sin(chi - gamma_p) = -V_c sin a, with a = beta_c - gamma_p. What is left
along the leg is the along-track speed over ground

    V_along = V_c cos a + sqrt(U^2 - (V_c sin a)^2)        [m/s].

The leg is infeasible when the root is imaginary (the cross-current is stronger than the ship)
or when V_along is below ``min_progress_speed``; feasible but slow below
``slow_progress_speed``. The check runs on the observer's estimate once it has settled
(``feasibility_settle_time`` after the first measurement) and judges the active leg and every
leg after it, so an impossible mission is known as soon as the current is. A mission is judged
infeasible only on evidence that holds up: the verdict must be infeasible at every check for
``feasibility_confirm_time`` (a moment's estimate, biased by the sway through the water in a
turn, is not enough; until then the verdict is ``suspect``).

The worst remaining leg, in a cost independent of the number of legs. For U > V_c, V_along
falls monotonically with |a| on [0, pi]: dV/d|a| = -V_c sin|a| (1 + V_c cos a / root) < 0, as
root > V_c |cos a| when U > V_c. For U <= V_c, a leg with cos a < 0 has V_along <= 0 (or no
root), so the leg nearest the upstream direction is infeasible whenever any leg is. Either way
the leg to judge is the remaining leg whose direction is nearest to beta_c + pi (ties: the
first), found by bisection in the sorted directions (:class:`LegDirections`), O(log legs) per
check, instead of a pass over every remaining leg (34.6 ms per /odom with 100,000 legs).

One ship or many: :func:`along_track_speed`, :func:`upstream_distance`,
:func:`confirm_infeasible` and :func:`loop_step` take floats or numpy arrays (one element per
run) through :mod:`ship_common.xp`; :func:`mission_check` is the node's and ``run_batch``'s
step, and the fleet (:mod:`ship_mission.fleet`) calls the same functions on arrays.

Heading loops. The wrapped heading change (ship_common.angles.wrap_to_pi) is summed along each
leg; every full turn of 360 deg in one direction counts one loop and the sum restarts. A ship
that circles on a leg is reported; weaving does not add up, as its changes cancel.
"""

import bisect
import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from ship_common.angles import TWO_PI, wrap_to_pi
from ship_common.params import ParameterError, param, validate_fields
from ship_common.xp import new_tuple, ops, Ops, SCALAR
from waypoint_manager.current_observer import (observe_current, ObserverParams,
                                               ObserverState)

OK, SETTLING, SLOW, INFEASIBLE = 'ok', 'settling', 'slow', 'infeasible'
#: Infeasible by the estimate, not yet for ``feasibility_confirm_time``.
SUSPECT = 'suspect'


@dataclass(frozen=True)
class CheckParams:
    """Parameters of the feasibility check."""

    check_feasibility: bool = param(True, 'Judge each remaining leg against the estimated '
                                    'current (an infeasible leg is an ERROR)')
    min_progress_speed: float = param(
        0.05, 'Along-track speed over ground below which a leg is infeasible', 'm/s', 0.0, 50.0)
    slow_progress_speed: float = param(
        0.2, 'Along-track speed over ground below which a feasible leg is slow (WARN)', 'm/s',
        0.0, 50.0)
    feasibility_settle_time: float = param(
        50.0, 'Time after the first odometry before legs are judged (let the current '
        'estimate settle: 5 observer time constants)', 's', 0.0, 1e5)
    feasibility_confirm_time: float = param(
        20.0, 'A leg is judged infeasible only when every check says so for this long (a '
        "turn's biased estimate is not enough)", 's', 0.0, 1e5)

    def __post_init__(self) -> None:
        """Validate every field; the slow threshold may not be below the minimum."""
        validate_fields(self)
        if self.slow_progress_speed < self.min_progress_speed:
            raise ParameterError('slow_progress_speed', 'must be >= min_progress_speed (%g)'
                                 % self.min_progress_speed)


class LegFeasibility(NamedTuple):
    """The velocity triangle of one leg (a named tuple: cheap to make)."""

    leg: int                #: leg, 0-based
    gamma_p: float          #: leg direction, clockwise from North [rad]
    speed_along: float      #: along-track speed over ground [m/s]; NaN when imaginary
    current_along: float    #: V_c cos a [m/s]
    current_cross: float    #: V_c sin a [m/s]
    u_water: float          #: speed through the water U [m/s]
    verdict: str            #: 'ok', 'slow' or 'infeasible'

    def describe(self, v_c: float, beta_c: float, minimum: float) -> str:
        """One line with the numbers, e.g. for /diagnostics."""
        where = ('leg %d (%.0f deg): ' % (self.leg + 1, math.degrees(self.gamma_p) % 360.0))
        cur = ('estimated current %.2f m/s toward %.0f deg, speed through the water %.2f m/s'
               % (v_c, math.degrees(beta_c) % 360.0, self.u_water))
        if math.isnan(self.speed_along):
            return (where + 'cross-current %.2f m/s exceeds the speed through the water: no '
                    'heading holds the leg (%s)' % (abs(self.current_cross), cur))
        if self.verdict == INFEASIBLE:
            return (where + 'along-track speed over ground %.3f m/s < minimum progress %.3f '
                    'm/s (%s)' % (self.speed_along, minimum, cur))
        return where + 'along-track speed over ground %.3f m/s (%s)' % (self.speed_along, cur)


def along_track_speed(u_water: float, v_n: float, v_e: float, gamma_p: float,
                      xp: Ops | None = None) -> tuple[float, float, float]:
    """
    Along-track speed over ground on a leg of direction gamma_p (velocity triangle).

    :param u_water: speed through the water U [m/s]
    :param v_n: current toward north [m/s]
    :param v_e: current toward east [m/s]
    :param gamma_p: leg direction, eq. (2), clockwise from North [rad]
    :param xp: the op namespace of the values when the caller has it
    :returns: (V_c cos a + sqrt(U^2 - (V_c sin a)^2), V_c cos a, V_c sin a) [m/s], the first
        NaN when U < |V_c sin a|
    """
    xp = xp or ops(v_n + gamma_p)
    c, s = xp.cos(gamma_p), xp.sin(gamma_p)
    along = v_n * c + v_e * s
    cross = -v_n * s + v_e * c
    rad = u_water * u_water - cross * cross
    return xp.where(rad >= 0.0, along + xp.sqrt(xp.maximum(rad, 0.0)), math.nan), along, cross


def upstream_distance(gamma_p: Any, v_n: Any, v_e: Any) -> Any:
    """
    Angle [rad] between a leg's direction and the upstream direction beta_c + pi.

    The leg with the smallest distance is the worst (module docstring). Floats or arrays.
    """
    xp = ops(gamma_p + v_n)
    return xp.abs(wrap_to_pi(gamma_p - (xp.atan2(v_e, v_n) + math.pi)))


def confirm_infeasible(since: Any, t: float, infeasible_now: Any, confirm_time: float,
                       xp: Ops | None = None) -> tuple[Any, Any]:
    """
    Confirm an infeasible verdict over a window: (new ``since``, confirmed).

    :param since: time the verdict became infeasible and stayed so [s], NaN if it is not
    :param t: time of this check [s]
    :param infeasible_now: this check's verdict is infeasible (bool, or a mask over runs)
    :param xp: the op namespace of ``since`` when the caller has it
    :returns: ``since`` after this check, and whether it has held for ``confirm_time``
    """
    xp = xp or ops(since)
    since = xp.where(infeasible_now, xp.where(xp.isnan(since), t, since), math.nan)
    return since, infeasible_now & (t - since >= confirm_time)


def judge_leg(leg: int, gamma_p: float, u_water: float, v_n: float, v_e: float,
              p: CheckParams, xp: Ops | None = None) -> LegFeasibility:
    """Judge one leg: 'infeasible', 'slow' or 'ok' (see the module docstring)."""
    speed, along, cross = along_track_speed(u_water, v_n, v_e, gamma_p, xp)
    if not speed >= p.min_progress_speed:       # NaN (imaginary root) is infeasible too
        verdict = INFEASIBLE
    elif speed < p.slow_progress_speed:
        verdict = SLOW
    else:
        verdict = OK
    return new_tuple(LegFeasibility, (leg, gamma_p, speed, along, cross, u_water, verdict))


class LegDirections(tuple):
    """
    Directions gamma_p of the legs [rad] (a tuple), with the worst remaining leg by bisection.

    The directions of the legs from ``start`` on are sorted once per ``start`` (the active leg
    only grows: once per leg), so that :meth:`worst` costs O(log legs).
    """

    def _suffix(self, start: int) -> tuple[list[float], list[int]]:
        cached = getattr(self, '_cached', None)
        if cached is None or cached[0] != start:
            g = np.asarray(self[start:], dtype=float)
            order = np.lexsort((np.arange(len(g)), g))
            cached = (start, [float(v) for v in g[order]], [int(i) + start for i in order])
            self._cached = cached
        return cached[1], cached[2]

    def worst(self, start: int, v_n: float, v_e: float) -> int:
        """Return the leg >= start nearest the upstream direction (:func:`upstream_distance`)."""
        keys, legs = self._suffix(start)
        n = len(keys)
        upstream = math.atan2(v_e, v_n) + math.pi
        i = bisect.bisect_left(keys, wrap_to_pi(upstream))
        right = i % n
        left = bisect.bisect_left(keys, keys[i - 1])   # the first of a run of equal keys
        # upstream_distance of the two neighbours (the same formula, on floats)
        d_left, d_right = abs(wrap_to_pi(keys[left] - upstream)), abs(wrap_to_pi(
            keys[right] - upstream))
        if d_right < d_left or (d_right == d_left and legs[right] < legs[left]):
            return legs[right]
        return legs[left]


def leg_directions(waypoints: npt.NDArray[np.float64]) -> LegDirections:
    """Directions gamma_p of the chords between consecutive waypoints (N, E) [rad]."""
    d = np.diff(np.asarray(waypoints, dtype=float), axis=0)
    return LegDirections(float(g) for g in np.arctan2(d[:, 1], d[:, 0]))


class LoopState(NamedTuple):
    """Heading-loop counter: turning summed on the current leg (a named tuple: cheap to make)."""

    leg: int = -1                #: leg of the last sample
    psi: float | None = None     #: heading of the last sample [rad]
    turned: float = 0.0          #: signed turning on this leg since the last loop [rad]
    loops: int = 0               #: loops in the whole mission
    leg_loops: int = 0           #: loops on the current leg


def loop_step(leg_prev: Any, psi_prev: Any, turned: Any, loops: Any, leg_loops: Any,
              leg: Any, psi: Any) -> tuple[Any, Any, Any]:
    """
    Add one heading sample [rad] to the turning on the leg: (turned, loops, leg_loops).

    A new leg restarts the sum; a full 360 deg of turning on one leg is one loop. Floats or
    arrays (``psi_prev`` is not read where the leg changed).
    """
    xp = ops(psi)
    same = leg == leg_prev
    turned = xp.where(same, turned + wrap_to_pi(psi - xp.where(same, psi_prev, psi)), 0.0)
    full = xp.abs(turned) >= TWO_PI
    turned = xp.where(full, turned - xp.copysign(TWO_PI, turned), turned)
    return turned, loops + 1 * full, xp.where(same, leg_loops, 0) + 1 * full


def count_heading_loops(state: LoopState, leg: int, psi: float) -> LoopState:
    """
    Add one heading sample [rad]; a full 360 deg of turning on one leg is one loop.

    :func:`loop_step` on floats, written with plain branches: the metrics call this once per
    sample of every series (the fleet's equality with run_batch tests that the two agree).
    """
    if leg != state.leg:
        return LoopState(leg, psi, 0.0, state.loops, 0)
    turned = state.turned + wrap_to_pi(psi - state.psi)
    loops, leg_loops = state.loops, state.leg_loops
    if abs(turned) >= TWO_PI:
        turned -= math.copysign(TWO_PI, turned)
        loops, leg_loops = loops + 1, leg_loops + 1
    return new_tuple(LoopState, (leg, psi, turned, loops, leg_loops))


def heading_loops_per_leg(psi: npt.ArrayLike, leg: npt.ArrayLike) -> dict[str, int]:
    """
    Count the heading loops of a series on each leg ({leg index: loops}), NaN skipped.

    :func:`count_heading_loops` sample by sample, in numpy: on each run of samples on one leg
    the turning is the running sum of the wrapped heading steps (``np.cumsum`` adds in the
    same order), restarted after each loop from the remainder, so the counts are the same.
    A leg met again later counts from zero again (the last visit's loops are reported).
    """
    p = np.asarray(psi, dtype=float)
    k = np.asarray(leg, dtype=float)
    ok = np.isfinite(p) & np.isfinite(k)
    p, legs = p[ok], k[ok].astype(np.int64)
    out: dict[str, int] = {}
    if not len(p):
        return out
    starts = np.flatnonzero(np.concatenate(([True], legs[1:] != legs[:-1])))
    ends = np.concatenate((starts[1:], [len(p)]))
    for a, b in zip(starts, ends):
        steps = wrap_to_pi(p[a + 1:b] - p[a:b - 1])
        loops, start, turned = 0, 0, 0.0
        while start < len(steps):
            run = np.cumsum(np.concatenate(([turned], steps[start:])))[1:]
            hit = np.flatnonzero(np.abs(run) >= TWO_PI)
            if not len(hit):
                break
            i = int(hit[0])
            turned = float(run[i]) - math.copysign(TWO_PI, float(run[i]))
            loops, start = loops + 1, start + i + 1
        out[str(int(legs[a]))] = loops
    return out


def heading_loops(psi: npt.ArrayLike, leg: npt.ArrayLike) -> int:
    """Count the heading loops of a whole series (headings [rad], legs), NaN samples skipped."""
    return sum(heading_loops_per_leg(psi, leg).values())


class CheckState(NamedTuple):
    """State of :func:`mission_check` (a named tuple: cheap to make)."""

    observer: ObserverState = ObserverState()
    loops: LoopState = LoopState()
    #: time since when every check said infeasible [s], NaN if the last did not
    infeasible_since: float = math.nan


class CheckReport(NamedTuple):
    """What one step of the checks found (a named tuple: cheap to make)."""

    current: ObserverState             #: the current estimate
    verdict: str                       #: 'settling', 'ok', 'slow', 'suspect', 'infeasible', 'off'
    leg: LegFeasibility | None         #: the leg the verdict is about (worst remaining)
    note: str                          #: the message when no leg was judged
    loops: int                         #: heading loops in the mission
    leg_loops: int                     #: heading loops on the active leg
    minimum: float = 0.0               #: min_progress_speed the leg was judged against [m/s]
    since: float = math.nan            #: start of the infeasible verdicts [s] (NaN: none)

    @property
    def message(self) -> str:
        """One line for people, with the numbers (built on demand: /diagnostics, the end)."""
        if self.leg is None:
            return self.note
        text = self.leg.describe(self.current.speed(), self.current.direction(), self.minimum)
        if self.verdict == SUSPECT:
            return text + ' (suspect since %.1f s, not yet confirmed)' % self.since
        return text


def mission_check(state: CheckState, t: float, leg: int, u: float, v: float, psi: float,
                  u_water: float | None, gammas: tuple[float, ...], op: ObserverParams,
                  cp: CheckParams) -> tuple[CheckReport, CheckState]:
    """
    One step: update the current estimate and the loop counter, judge the remaining legs.

    The legs are judged once the estimate has settled; an infeasible verdict is reported as
    ``suspect`` until it has held for ``feasibility_confirm_time`` (module docstring).

    :param t: measurement time [s]; ``leg`` the active leg (0-based)
    :param u: surge over ground [m/s]; ``v`` sway over ground [m/s]; ``psi`` heading [rad]
    :param u_water: measured surge speed through the water [m/s] or None
    :param gammas: leg directions (:func:`leg_directions`; a plain tuple is indexed here)
    """
    obs = observe_current(state.observer, t, u, v, psi, u_water, op)
    loops = count_heading_loops(state.loops, leg, psi)
    if not cp.check_feasibility:
        return CheckReport(obs, 'off', None, 'feasibility check off', loops.loops,
                           loops.leg_loops), CheckState(obs, loops)
    age = obs.age()
    if age < cp.feasibility_settle_time:
        return CheckReport(obs, SETTLING, None, 'current estimate settling (%.0f of %.0f s)'
                           % (age, cp.feasibility_settle_time), loops.loops,
                           loops.leg_loops), CheckState(obs, loops)
    if not isinstance(gammas, LegDirections):
        gammas = LegDirections(gammas)
    # One ship: floats throughout (the scalar namespace, no look-up per call).
    worst_k = gammas.worst(min(max(leg, 0), len(gammas) - 1), obs.v_n, obs.v_e)
    worst = judge_leg(worst_k, gammas[worst_k], obs.u_w, obs.v_n, obs.v_e, cp, SCALAR)
    since, confirmed = confirm_infeasible(state.infeasible_since, t,
                                          worst.verdict == INFEASIBLE,
                                          cp.feasibility_confirm_time, SCALAR)
    verdict = worst.verdict
    if verdict == INFEASIBLE and not confirmed:
        verdict = SUSPECT
    return (new_tuple(CheckReport, (obs, verdict, worst, '', loops.loops, loops.leg_loops,
                                    cp.min_progress_speed, since)),
            new_tuple(CheckState, (obs, loops, since)))


__all__ = ['CheckParams', 'CheckReport', 'CheckState', 'INFEASIBLE', 'LegDirections',
           'LegFeasibility', 'LoopState', 'OK', 'SETTLING', 'SLOW', 'SUSPECT',
           'along_track_speed', 'confirm_infeasible', 'count_heading_loops', 'heading_loops',
           'judge_leg', 'leg_directions', 'loop_step', 'mission_check', 'upstream_distance']
