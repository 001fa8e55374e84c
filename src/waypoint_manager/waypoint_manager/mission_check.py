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
leg after it, so an impossible mission is known as soon as the current is.

Heading loops. The wrapped heading change (ship_common.angles.wrap_to_pi) is summed along each
leg; every full turn of 360 deg in one direction counts one loop and the sum restarts. A ship
that circles on a leg is reported; weaving does not add up, as its changes cancel.
"""

import math
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from ship_common.angles import TWO_PI, wrap_to_pi
from ship_common.params import ParameterError, param, validate_fields
from waypoint_manager.current_observer import (observe_current, ObserverParams,
                                               ObserverState)

OK, SETTLING, SLOW, INFEASIBLE = 'ok', 'settling', 'slow', 'infeasible'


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

    def __post_init__(self) -> None:
        """Validate every field; the slow threshold may not be below the minimum."""
        validate_fields(self)
        if self.slow_progress_speed < self.min_progress_speed:
            raise ParameterError('slow_progress_speed', 'must be >= min_progress_speed (%g)'
                                 % self.min_progress_speed)


@dataclass(frozen=True)
class LegFeasibility:
    """The velocity triangle of one leg."""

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


def along_track_speed(u_water: float, v_n: float, v_e: float, gamma_p: float
                      ) -> tuple[float, float, float]:
    """
    Along-track speed over ground on a leg of direction gamma_p (velocity triangle).

    :param u_water: speed through the water U [m/s]
    :param v_n: current toward north [m/s]
    :param v_e: current toward east [m/s]
    :param gamma_p: leg direction, eq. (2), clockwise from North [rad]
    :returns: (V_c cos a + sqrt(U^2 - (V_c sin a)^2), V_c cos a, V_c sin a) [m/s], the first
        NaN when U < |V_c sin a|
    """
    c, s = math.cos(gamma_p), math.sin(gamma_p)
    along = v_n * c + v_e * s
    cross = -v_n * s + v_e * c
    rad = u_water * u_water - cross * cross
    return (along + math.sqrt(rad) if rad >= 0.0 else float('nan')), along, cross


def judge_leg(leg: int, gamma_p: float, u_water: float, v_n: float, v_e: float,
              p: CheckParams) -> LegFeasibility:
    """Judge one leg: 'infeasible', 'slow' or 'ok' (see the module docstring)."""
    speed, along, cross = along_track_speed(u_water, v_n, v_e, gamma_p)
    if not speed >= p.min_progress_speed:       # NaN (imaginary root) is infeasible too
        verdict = INFEASIBLE
    elif speed < p.slow_progress_speed:
        verdict = SLOW
    else:
        verdict = OK
    return LegFeasibility(leg, gamma_p, speed, along, cross, u_water, verdict)


def leg_directions(waypoints: npt.NDArray[np.float64]) -> tuple[float, ...]:
    """Directions gamma_p of the chords between consecutive waypoints (N, E) [rad]."""
    d = np.diff(np.asarray(waypoints, dtype=float), axis=0)
    return tuple(float(g) for g in np.arctan2(d[:, 1], d[:, 0]))


@dataclass(frozen=True)
class LoopState:
    """Heading-loop counter: turning summed on the current leg."""

    leg: int = -1                #: leg of the last sample
    psi: float | None = None     #: heading of the last sample [rad]
    turned: float = 0.0          #: signed turning on this leg since the last loop [rad]
    loops: int = 0               #: loops in the whole mission
    leg_loops: int = 0           #: loops on the current leg


def count_heading_loops(state: LoopState, leg: int, psi: float) -> LoopState:
    """Add one heading sample [rad]; a full 360 deg of turning on one leg is one loop."""
    if leg != state.leg:
        return LoopState(leg, psi, 0.0, state.loops, 0)
    assert state.psi is not None
    turned = state.turned + wrap_to_pi(psi - state.psi)
    loops, leg_loops = state.loops, state.leg_loops
    if abs(turned) >= TWO_PI:
        turned -= math.copysign(TWO_PI, turned)
        loops, leg_loops = loops + 1, leg_loops + 1
    return LoopState(leg, psi, turned, loops, leg_loops)


def heading_loops_per_leg(psi: npt.ArrayLike, leg: npt.ArrayLike) -> dict[str, int]:
    """Count the heading loops of a series on each leg ({leg index: loops}), NaN skipped."""
    st = LoopState()
    out: dict[str, int] = {}
    for p, k in zip(np.asarray(psi, dtype=float), np.asarray(leg, dtype=float)):
        if math.isfinite(p) and math.isfinite(k):
            st = count_heading_loops(st, int(k), float(p))
            out[str(int(k))] = st.leg_loops
    return out


def heading_loops(psi: npt.ArrayLike, leg: npt.ArrayLike) -> int:
    """Count the heading loops of a whole series (headings [rad], legs), NaN samples skipped."""
    return sum(heading_loops_per_leg(psi, leg).values())


@dataclass(frozen=True)
class CheckState:
    """State of :func:`mission_check`."""

    observer: ObserverState = field(default_factory=ObserverState)
    loops: LoopState = field(default_factory=LoopState)


@dataclass(frozen=True)
class CheckReport:
    """What one step of the checks found."""

    current: ObserverState             #: the current estimate
    verdict: str                       #: 'settling', 'ok', 'slow', 'infeasible' (or 'off')
    leg: LegFeasibility | None         #: the leg the verdict is about (worst remaining)
    message: str                       #: one line for people, with the numbers
    loops: int                         #: heading loops in the mission
    leg_loops: int                     #: heading loops on the active leg


def mission_check(state: CheckState, t: float, leg: int, u: float, v: float, psi: float,
                  u_water: float | None, gammas: tuple[float, ...], op: ObserverParams,
                  cp: CheckParams) -> tuple[CheckReport, CheckState]:
    """
    One step: update the current estimate and the loop counter, judge the remaining legs.

    :param t: measurement time [s]; ``leg`` the active leg (0-based)
    :param u: surge over ground [m/s]; ``v`` sway over ground [m/s]; ``psi`` heading [rad]
    :param u_water: measured surge speed through the water [m/s] or None
    :param gammas: leg directions (:func:`leg_directions`)
    """
    obs = observe_current(state.observer, t, u, v, psi, u_water, op)
    loops = count_heading_loops(state.loops, leg, psi)
    new = CheckState(obs, loops)
    if not cp.check_feasibility:
        return CheckReport(obs, 'off', None, 'feasibility check off', loops.loops,
                           loops.leg_loops), new
    if obs.age() < cp.feasibility_settle_time:
        return CheckReport(obs, SETTLING, None, 'current estimate settling (%.0f of %.0f s)'
                           % (obs.age(), cp.feasibility_settle_time), loops.loops,
                           loops.leg_loops), new
    # The worst remaining leg: the first infeasible one, else the slowest (plain floats here,
    # one LegFeasibility for the answer: this runs at every odometry message).
    worst_k, worst_speed = -1, math.inf
    for k in range(min(max(leg, 0), len(gammas) - 1), len(gammas)):
        speed = along_track_speed(obs.u_w, obs.v_n, obs.v_e, gammas[k])[0]
        if not speed >= cp.min_progress_speed:
            worst_k = k
            break
        if speed < worst_speed:
            worst_k, worst_speed = k, speed
    worst = judge_leg(worst_k, gammas[worst_k], obs.u_w, obs.v_n, obs.v_e, cp)
    msg = worst.describe(obs.speed(), obs.direction(), cp.min_progress_speed)
    return CheckReport(obs, worst.verdict, worst, msg, loops.loops, loops.leg_loops), new


__all__ = ['CheckParams', 'CheckReport', 'CheckState', 'INFEASIBLE', 'LegFeasibility',
           'LoopState', 'OK', 'SETTLING', 'SLOW', 'along_track_speed', 'count_heading_loops',
           'heading_loops', 'judge_leg', 'leg_directions', 'mission_check']
