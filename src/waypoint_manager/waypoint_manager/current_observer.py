"""
Kinematic observer of the ocean current (pure; no rclpy).

Kinematics of a ship in a uniform current (paper eq. 10, Fossen 2011 eq. 2.101): the velocity
over ground is the velocity through the water plus the current,

    [x_dot, y_dot] = R(psi) [u_r, v_r] + [V_cn, V_ce]        (NED) [m/s].

A vessel measures the velocity over ground (GNSS, here /odom's twist), the heading, and the
surge speed through the water u_r with a log (here /speed_through_water). The sway speed through
the water v_r is not measured and is taken as zero: the estimate is biased by R(psi) [0, v_r]
while the ship turns or drifts, which the low-pass filter averages. Without a log, u_r is
assumed to be ``assumed_speed_through_water`` (the governor's desired speed).

The residual c_k = v_og - R(psi) [u_r, 0] is low-pass filtered with time constant tau,
exactly discretised (alpha = 1 - exp(-dt / tau)); the estimate starts at zero, so after a time
t its error from a constant current V_c is |V_c| exp(-t / tau): 5 tau brings it within 0.7 %.
"""

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

from ship_common.frames import body_to_ned
from ship_common.params import param, validate_fields
from ship_common.xp import new_tuple, ops


@dataclass(frozen=True)
class ObserverParams:
    """Parameters of the current observer."""

    current_time_constant: float = param(
        10.0, 'Time constant tau of the current observer (low-pass of the velocity '
        'residual)', 's', 0.0, 1e4, low_open=True)
    assumed_speed_through_water: float = param(
        0.41, 'Surge speed through the water assumed when /speed_through_water is absent '
        '(the desired speed)', 'm/s', 0.0, 50.0)

    def __post_init__(self) -> None:
        """Validate every field."""
        validate_fields(self)


class ObserverState(NamedTuple):
    """Current estimate and the filtered speed through the water (a named tuple: cheap)."""

    v_n: float = 0.0                 #: current toward north [m/s]
    v_e: float = 0.0                 #: current toward east [m/s]
    u_w: float = float('nan')        #: filtered surge speed through the water [m/s]
    t: float | None = None           #: time of the last update [s]
    t_first: float | None = None     #: time of the first update [s]

    def age(self) -> float:
        """Return the time since the first update [s] (0 before it)."""
        return 0.0 if self.t is None or self.t_first is None else self.t - self.t_first

    def speed(self) -> float:
        """Return the estimated current speed |V_c| [m/s]."""
        return math.hypot(self.v_n, self.v_e)

    def direction(self) -> float:
        """Return the direction the current flows toward, clockwise from North [rad]."""
        return math.atan2(self.v_e, self.v_n)


#: Rotate a body velocity over ground (u surge, v sway to starboard) to NED [m/s]: the one
#: rotation of :func:`ship_common.frames.body_to_ned`.
velocity_over_ground_ned = body_to_ned


def current_residual(u: Any, v: Any, psi: Any, u_water: Any) -> tuple[Any, Any]:
    """
    One measurement of the current, NED [m/s]: v_og - R(psi) [u_r, 0] (eq. 10, module doc).

    Floats or arrays (one element per run).
    """
    xp = ops(psi)
    vn, ve = body_to_ned(u, v, psi, xp)
    return vn - u_water * xp.cos(psi), ve - u_water * xp.sin(psi)


def observer_gain(dt: float, tau: float) -> float:
    """Exact discretisation of the low-pass: alpha = 1 - exp(-dt / tau) (dt < 0 taken as 0)."""
    return 1.0 - math.exp(-max(dt, 0.0) / tau)


def observe_current(state: ObserverState, t: float, u: float, v: float, psi: float,
                    u_water: float | None, p: ObserverParams) -> ObserverState:
    """
    Advance the observer by one measurement.

    :param t: time of the measurement [s]
    :param u: surge velocity over ground [m/s]
    :param v: sway velocity over ground [m/s], positive to starboard
    :param psi: heading, clockwise from North [rad]
    :param u_water: measured surge speed through the water [m/s], or None (then the assumed
        speed is used)
    :returns: the new state (the input is unchanged)
    """
    uw = p.assumed_speed_through_water if u_water is None else u_water
    if state.t is None:
        # No prior knowledge of the current: it starts at zero; the speed is measured directly.
        return ObserverState(0.0, 0.0, uw, t, t)
    rn, re = current_residual(u, v, psi, uw)
    alpha = observer_gain(t - state.t, p.current_time_constant)
    return new_tuple(ObserverState, (state.v_n + alpha * (rn - state.v_n),
                                     state.v_e + alpha * (re - state.v_e),
                                     state.u_w + alpha * (uw - state.u_w), t, state.t_first))


__all__ = ['ObserverParams', 'ObserverState', 'current_residual', 'observe_current',
           'observer_gain', 'velocity_over_ground_ned']
