"""
Time-varying vector-field guidance law (paper eqs. 6, 13 and 43).

NED notation throughout: x north, y east [m]; angles clockwise from North [rad]; the
cross-track error y_e is positive when the ship is to starboard of the path.

The law::

    chi_d = gamma_p - sgn(y_e) atan((|y_e| / Delta)^theta(t, y_e))        (13)
    psi_d = chi_d - beta,   beta = atan2(v, u)                            (43)

with theta(t, y_e) = theta_0 + k_theta |y_e| (the paper: 1 + 0.4 |y_e|). With theta = 1 it is
proportional line-of-sight guidance, atan(y_e / Delta).
"""

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ship_common.angles import wrap_to_pi
from ship_common.params import ParameterError, param, validate_fields

ThetaFunction = Callable[[float, float], float]
"""theta(t, y_e): time [s] and cross-track error [m] to the exponent [-]."""


@dataclass(frozen=True)
class GuidanceParams:
    """Parameters of the guidance core; defaults are the paper's (section 6)."""

    delta: float = param(6.5, 'Look-ahead distance Delta of eq. (13) (paper: 2 Lpp)', 'm',
                         0.0, 1e4, low_open=True)
    theta_0: float = param(1.0, 'theta(t, 0) of the exponent theta(t, y_e) = theta_0 + '
                           'theta_gain |y_e|; the Property needs theta_0 >= 1', '1', 1.0, 100.0)
    theta_gain: float = param(0.4, 'Growth of theta with |y_e| (paper: 0.4); >= 0 keeps theta '
                              'non-decreasing (eq. 32)', '1/m', 0.0, 100.0)
    crab_compensation: bool = param(True, 'Subtract the crab angle beta = atan2(v, u) (eq. 43)')
    min_speed_for_crab: float = param(
        0.02, 'Below this speed over ground beta is taken as 0 (atan2 of noise)', 'm/s', 0.0,
        10.0)

    def __post_init__(self) -> None:
        """Validate every field (finite, in range)."""
        validate_fields(self)

    def theta(self) -> ThetaFunction:
        """Return the affine exponent function these parameters describe."""
        th0, k = self.theta_0, self.theta_gain

        def theta(t: float, y_e: float) -> float:
            del t
            return th0 + k * abs(y_e)
        return theta


def check_theta(theta: ThetaFunction, y_max: float = 100.0, t: float = 0.0) -> None:
    """
    Refuse a theta(t, y_e) that breaks the paper's Property (Definition before eq. 32).

    theta(t, 0) >= 1 and theta non-decreasing in |y_e| (checked on a grid of |y_e| in
    [0, y_max] m on both sides); values must be finite.
    """
    grid = np.linspace(0.0, y_max, 401)
    for side in (1.0, -1.0):
        vals = [theta(t, side * g) for g in grid]
        if not all(math.isfinite(v) for v in vals):
            raise ParameterError('theta', 'theta(t, y_e) must be finite')
        if vals[0] < 1.0:
            raise ParameterError('theta', 'theta(t, 0) = %g < 1 breaks the Property' % vals[0])
        if any(b < a - 1e-12 for a, b in zip(vals, vals[1:])):
            raise ParameterError('theta', 'theta(t, y_e) must be non-decreasing in |y_e|')


def cross_track_error(x: float, y: float, x_p: float, y_p: float, gamma_p: float) -> float:
    """
    Cross-track error, eq. (6) [m]: positive when (x, y) is to starboard of the path.

    :param x: ship north [m]
    :param y: ship east [m]
    :param x_p: origin of the path-tangential frame, north [m]
    :param y_p: origin of the path-tangential frame, east [m]
    :param gamma_p: path-tangential angle [rad]
    """
    return -(x - x_p) * math.sin(gamma_p) + (y - y_p) * math.cos(gamma_p)


def vector_field_angle(y_e: float, delta: float, theta: float) -> float:
    """
    Return sgn(y_e) atan((|y_e|/Delta)^theta) [rad] without overflow (eq. 13).

    Computed as atan(exp(theta ln(|y_e|/Delta))), folded so that a huge exponent gives pi/2
    instead of an overflow.
    """
    if y_e == 0.0:
        return 0.0
    z = theta * math.log(abs(y_e) / delta)
    mag = 0.5 * math.pi - math.atan(math.exp(-z)) if z > 0.0 else math.atan(math.exp(z))
    return math.copysign(mag, y_e)


def crab_angle(u: float, v: float, min_speed: float = 0.0) -> float:
    """Crab angle beta = atan2(v, u) [rad] from the body velocity over ground (eq. 10)."""
    if math.hypot(u, v) <= min_speed:
        return 0.0
    return math.atan2(v, u)


@dataclass(frozen=True)
class GuidanceOutput:
    """One evaluation of the guidance law."""

    y_e: float     #: cross-track error, eq. (6) [m]
    theta: float   #: theta(t, y_e) [-]
    chi_d: float   #: desired course, eq. (13) [rad], wrapped
    beta: float    #: crab angle used [rad]
    psi_d: float   #: desired heading, eq. (43) [rad], wrapped


def guidance(t: float, x: float, y: float, u: float, v: float, x_p: float, y_p: float,
             gamma_p: float, params: GuidanceParams,
             theta_fn: ThetaFunction | None = None) -> GuidanceOutput:
    """
    Evaluate the vector-field law, eqs. (6), (13) and (43).

    :param t: time [s] (for a time-varying theta)
    :param x: ship north [m]
    :param y: ship east [m]
    :param u: surge speed over ground [m/s]
    :param v: sway speed over ground [m/s], positive to starboard
    :param x_p: path-tangential origin north [m]
    :param y_p: path-tangential origin east [m]
    :param gamma_p: path-tangential angle [rad]
    :param theta_fn: theta(t, y_e); default the affine one of ``params`` (check custom ones
        with :func:`check_theta` first)
    """
    y_e = cross_track_error(x, y, x_p, y_p, gamma_p)
    th = (theta_fn or params.theta())(t, y_e)
    chi_d = wrap_to_pi(gamma_p - vector_field_angle(y_e, params.delta, th))
    beta = crab_angle(u, v, params.min_speed_for_crab) if params.crab_compensation else 0.0
    psi_d = wrap_to_pi(chi_d - beta)
    return GuidanceOutput(y_e, th, chi_d, beta, psi_d)
