"""
Guidance laws for path following: the paper's vector field (eqs. 6, 13, 43) and baselines.

NED notation throughout: x north, y east [m]; angles clockwise from North [rad]; the
cross-track error y_e is positive when the ship is to starboard of the path (eq. 6).

Every law is one pure function with the same signature (:data:`LawFunction`)::

    law(inputs: LawInputs) -> LawResult(chi_d, beta, theta, state)

    inputs.y_e      cross-track error, eq. (6) [m]
    inputs.gamma_p  path-tangential angle, eq. (2) [rad]
    inputs.beta_c   crab angle from the chosen crab-angle source [rad] (laws that estimate
                    their own compensation ignore it)
    inputs.state    GuidanceState before this evaluation (integral / adaptive / filter states)
    inputs.params   GuidanceParams
    inputs.dt       integration step since the previous evaluation [s] (0 on the first one
                    and across a gap)
    inputs.x, y     measured position, north and east [m]
    inputs.psi      measured heading [rad]
    inputs.u, v     measured surge and sway over ground [m/s]
    inputs.r        measured yaw rate [rad/s]
    inputs.chi      course over ground psi + atan2(v, u) [rad], not wrapped
    inputs.U        speed over ground hypot(u, v) [m/s]
    chi_d    desired course [rad] (not wrapped)
    beta     crab-angle compensation the law applies [rad]: psi_d = wrap(chi_d - beta)
    theta    exponent of the vector field [-] (1 for the line-of-sight laws, NaN for Nelson's)

Each argument may be a Python float or a numpy array of shape (N,): the laws are written once
with the elementwise operations of :func:`ship_common.xp.ops` (numpy's ufuncs for arrays,
``math`` for floats, which is faster on one value) and arithmetic masks instead of a
Python ``if`` on values, so one code path serves the suite's single ship and a vectorised
batch of ships.
:data:`LAWS` maps the built-in ``guidance_law`` names to the functions; laws of other
packages come in through the entry-point group ``vf_guidance.laws`` (:mod:`vf_guidance.plugins`)
and :func:`law_function` finds either. :func:`guidance` evaluates eq. (6), the crab-angle
source and the chosen law in one step, and is what both the guidance node and the in-process
runners call::

    output, state = guidance(x, y, u, v, x_p, y_p, gamma_p, state, params, dt, psi, r)

(psi and r default to NaN, and so then does chi: a caller without a heading gives a law none.)

The laws (psi_d = chi_d - beta):

=============  ==========================================================================
vector_field   chi_d = gamma_p - sgn(y_e) atan((|y_e|/Delta)^theta), theta = theta_0 +
               theta_gain |y_e|; beta = crab source (paper eqs. 13 and 43)
los            chi_d = gamma_p - atan(y_e/Delta); beta = crab source (proportional LOS,
               Fossen 2011, Handbook of Marine Craft Hydrodynamics and Motion Control)
ilos           psi_d = gamma_p - atan(Kp (y_e + kappa y_int)), Kp = 1/Delta,
               y_int' = Delta y_e / (Delta^2 + (y_e + kappa y_int)^2) (Borhaug, Pavlov and
               Pettersen 2008, CDC, "Integral LOS control for path following of underactuated
               marine surface vessels in the presence of constant ocean currents")
alos           psi_d = gamma_p - beta_hat - atan(y_e/Delta),
               beta_hat' = gamma Delta y_e / sqrt(Delta^2 + y_e^2) (Fossen, Pettersen and
               Galeazzi 2015, IEEE TCST 23(2), "Line-of-sight path following for Dubins paths
               with adaptive sideslip compensation of drift forces")
nelson         chi_d = gamma_p - chi_inf (2/pi) atan(k y_e); beta = crab source (Nelson,
               Barber, McLain and Beard 2007, IEEE TRO 23(3), "Vector field path following for
               miniature air vehicles", straight-line field)
=============  ==========================================================================

ILOS is written as the LOS course plus an implied compensation, chi_d = gamma_p -
atan(y_e/Delta) and beta = atan(Kp (y_e + kappa y_int)) - atan(y_e/Delta), so that the
heading is exactly the source's. Its integrator winds down by itself (the source's
denominator shrinks the rate when y_e + kappa y_int is large: the source's anti-windup);
ALOS's beta_hat is projected onto [-alos_beta_max, alos_beta_max] (parameter projection).
Both sources analyse one straight line from zero states: the states restart from zero on a
leg switch (a jump of gamma_p by more than ``leg_switch_angle`` between two evaluations)
unless ``reset_on_leg_switch`` is false. States integrate with the step's own y_e (explicit
in the state, ``s_k = s_{k-1} + dt f(y_e_k, s_{k-1})``), then the law uses s_k.

Gap rule (no jump after a gap): the states integrate over the step ``dt`` only when
0 <= dt <= ``max_integration_step``. A longer step is a gap (a pause, an odometry outage, a
stale period): :func:`integration_step` makes it 0, so that y_int, beta_hat and the crab-angle
low-pass are *frozen* over the gap (not restarted: the current they estimate did not change
while the guidance was silent) and integrate normally again from the next step. A forward
Euler step over the whole gap would move y_int by dt / (normal step) normal steps at once
(ILOS after a 20 s pause: -3.56 -> -0.78 where a normal step moves it 0.014).

Crab-angle source (``crab_source``): ``measured``, beta = atan2(v, u) of the velocity over
ground (eq. 43, the paper); ``filtered``, the same of a first-order low-pass of (u, v) with
time constant ``crab_filter_tau`` (started at the first measurement); ``none``, beta = 0.
"""

import math
from dataclasses import dataclass
from typing import Any, Callable, NamedTuple

import numpy as np

from ship_common.angles import wrap_to_pi
from ship_common.params import OpenChoices, ParameterError, param, validate_fields
from ship_common.xp import new_tuple, ops
from vf_guidance import plugins

#: The guidance laws, by ``guidance_law`` name (the first is the default).
LAW_NAMES = ('vector_field', 'los', 'ilos', 'alos', 'nelson')
#: Where the crab angle of the laws that use one comes from.
CRAB_SOURCES = ('measured', 'filtered', 'none')

Value = Any
"""A float or a numpy array of shape (N,) (one value per ship)."""

ThetaFunction = Callable[[float], float]
"""theta(y_e): cross-track error [m] to the exponent [-] (the paper's theta(t, y_e))."""


def vector_field_theta(y_e: Value, theta_0: float, theta_gain: float) -> Value:
    """
    Exponent of the vector field, theta(t, y_e) = theta_0 + theta_gain |y_e| [-] (eqs. 13, 43).

    The paper's is 1 + 0.4 |y_e|. Floats or numpy arrays of y_e [m].
    """
    return theta_0 + theta_gain * abs(y_e)


@dataclass(frozen=True)
class GuidanceParams:
    """Parameters of the guidance core; defaults are the paper's (section 6)."""

    guidance_law: str = param('vector_field', "Guidance law: the paper's time-varying vector "
                              'field (eqs. 13, 43), a baseline, or a law a package registers '
                              '(entry points vf_guidance.laws)',
                              choices=OpenChoices(LAW_NAMES, plugins.plugin_law_names,
                                                  plugins.refusal))
    delta: float = param(6.5, 'Look-ahead distance Delta of eq. (13), LOS, ILOS and ALOS '
                         '(paper: 2 Lpp)', 'm', 0.0, 1e4, low_open=True)
    theta_0: float = param(1.0, 'vector_field: theta(t, 0) of the exponent theta(t, y_e) = '
                           'theta_0 + theta_gain |y_e|; the Property needs theta_0 >= 1', '1',
                           1.0, 100.0)
    theta_gain: float = param(0.4, 'vector_field: growth of theta with |y_e| (paper: 0.4); >= 0 '
                              'keeps theta non-decreasing (eq. 32)', '1/m', 0.0, 100.0)
    crab_source: str = param('measured', 'Crab angle subtracted by vector_field, los and '
                             'nelson: measured atan2(v, u) over ground (eq. 43), its low-pass '
                             'filtered value, or none', choices=CRAB_SOURCES)
    crab_filter_tau: float = param(10.0, 'Time constant of the low-pass filter of the velocity '
                                   'over ground (crab_source: filtered)', 's', 0.0, 1e4,
                                   low_open=True)
    min_speed_for_crab: float = param(
        0.02, 'Below this speed over ground beta is taken as 0 (atan2 of noise)', 'm/s', 0.0,
        10.0)
    ilos_kappa: float = param(0.1, 'ilos: integral gain kappa (ours: about U/4, critical '
                              'damping of the linearised loop at 0.41 m/s)', 'm/s', 0.0, 100.0,
                              low_open=True)
    alos_gamma: float = param(0.0024, 'alos: adaptation gain gamma (ours: U/(4 Delta^2), '
                              'critical damping of the linearised loop)', '1/(m s)', 0.0, 10.0,
                              low_open=True)
    alos_beta_max: float = param(1.2, 'alos: beta_hat is projected onto [-max, max] '
                                 '(anti-windup)', 'rad', 0.0, 0.5 * math.pi, low_open=True)
    nelson_chi_inf: float = param(math.pi / 3.0, 'nelson: approach course chi_inf far from the '
                                  'path (ours: 60 deg; at 90 deg the field is LOS with Delta = '
                                  '1/k)', 'rad', 0.0, 0.5 * math.pi, low_open=True)
    nelson_k: float = param(3.0 / 13.0, 'nelson: transition gain k (ours: the slope of LOS at '
                            'the path, pi / (2 chi_inf Delta) = 3/13)', '1/m', 0.0, 100.0,
                            low_open=True)
    reset_on_leg_switch: bool = param(True, 'ilos, alos: restart y_int and beta_hat from 0 on '
                                      'a leg switch')
    leg_switch_angle: float = param(0.05, 'A jump of gamma_p larger than this between two '
                                    'evaluations is a leg switch', 'rad', 0.0, math.pi,
                                    low_open=True)
    max_integration_step: float = param(
        1.0, 'ilos, alos, filtered crab source: longest step the states integrate over; a '
        'longer one (a pause, an outage, a stale period) is a gap over which they are frozen',
        's', 0.0, 3600.0, low_open=True)

    def __post_init__(self) -> None:
        """Validate every field (finite, in range)."""
        validate_fields(self)

    def theta(self) -> ThetaFunction:
        """Return the affine exponent: y_e [m] -> theta_0 + theta_gain |y_e| [-]."""
        th0, k = self.theta_0, self.theta_gain

        def theta(y_e: float) -> float:
            return vector_field_theta(y_e, th0, k)
        return theta


class GuidanceState(NamedTuple):
    """
    State of the guidance between evaluations (floats, or arrays of shape (N,)); immutable.

    Start from :func:`initial_guidance_state`; reset it (a new one) when the law changes.
    """

    y_int: Value = 0.0          #: ILOS integral state [s] (y_int' is dimensionless)
    beta_hat: Value = 0.0       #: ALOS crab-angle estimate [rad]
    u_f: Value = math.nan       #: low-pass surge over ground [m/s] (NaN: not started)
    v_f: Value = math.nan       #: low-pass sway over ground [m/s] (NaN: not started)
    gamma_prev: Value = math.nan  #: gamma_p of the previous evaluation [rad] (NaN: none)


def initial_guidance_state(n: int | None = None) -> GuidanceState:
    """Return the initial state: floats for one ship, arrays of shape (n,) for a batch."""
    if n is None:
        return GuidanceState()
    z, nan = np.zeros(n), np.full(n, np.nan)
    return GuidanceState(z, z.copy(), nan, nan.copy(), nan.copy())


def check_theta(theta: ThetaFunction, y_max: float = 100.0) -> float:
    """
    Refuse a theta(y_e) that breaks the paper's Property (Definition before eq. 32, eq. 33).

    Refused: theta(0) < 1, theta decreasing in |y_e| (eq. 32) or not finite, checked on a grid
    of |y_e| in [0, y_max] m on both sides. Returns C_r of eq. (33), the minimum of
    g(y_e) = |y_e|^(theta - 1) on the grid (g(0) = 1 when theta(0) = 1; the paper's
    1 + 0.4 |y_e|: exp(-0.4/e) = 0.863). C_r = 0 whenever theta(0) > 1: then the proof's rate
    c(r) of eq. (40) is zero and the Theorem gives no exponential rate near the path.
    """
    grid = np.linspace(0.0, y_max, 4001)
    c_r = math.inf
    for side in (1.0, -1.0):
        vals = [theta(side * g) for g in grid]
        if not all(math.isfinite(v) for v in vals):
            raise ParameterError('theta', 'theta(t, y_e) must be finite')
        if vals[0] < 1.0:
            raise ParameterError('theta', 'theta(t, 0) = %g < 1 breaks the Property' % vals[0])
        if any(b < a - 1e-12 for a, b in zip(vals, vals[1:])):
            raise ParameterError('theta', 'theta(t, y_e) must be non-decreasing in |y_e|')
        g = [1.0 if y == 0.0 and th == 1.0 else float(y) ** (th - 1.0)
             for y, th in zip(grid, vals)]
        c_r = min(c_r, min(g))
    return c_r


def integration_step(dt: Value, max_step: float) -> Value:
    """
    Return the step [s] the law's states integrate over: dt, or 0 across a gap (gap rule).

    dt when 0 <= dt <= max_step, else 0 (a longer step, a negative one or NaN): the states are
    frozen over a gap and integrate normally from the next step (module docstring).
    """
    xp = ops(dt)
    ok = (dt >= 0.0) & (dt <= max_step)
    return xp.where(ok, dt, 0.0 * ok)


def cross_track_error(x: Value, y: Value, x_p: Value, y_p: Value, gamma_p: Value) -> Value:
    """
    Cross-track error, eq. (6) [m]: positive when (x, y) is to starboard of the path.

    :param x: ship north [m]
    :param y: ship east [m]
    :param x_p: origin of the path-tangential frame, north [m]
    :param y_p: origin of the path-tangential frame, east [m]
    :param gamma_p: path-tangential angle [rad]
    """
    xp = ops(x)
    return -(x - x_p) * xp.sin(gamma_p) + (y - y_p) * xp.cos(gamma_p)


def vector_field_angle(y_e: Value, delta: Value, theta: Value) -> Value:
    """
    Return sgn(y_e) atan((|y_e|/Delta)^theta) [rad] without overflow (eq. 13).

    With z = theta ln(|y_e|/Delta) and a = atan(e^-|z|): atan(e^z) = pi/2 - a for z > 0, a
    otherwise; e^-|z| <= 1 never overflows, y_e = 0 gives 0 and a huge exponent pi/2.
    """
    xp = ops(y_e)
    z = theta * xp.log(xp.maximum(xp.abs(y_e) / delta, 1e-300))
    a = xp.atan(xp.exp(-xp.abs(z)))
    return xp.copysign((z > 0.0) * (0.5 * math.pi - a) + (z <= 0.0) * a, y_e)


def crab_angle(u: Value, v: Value, min_speed: float = 0.0) -> Value:
    """Crab angle beta = atan2(v, u) [rad] from the body velocity over ground (eq. 10)."""
    xp = ops(u)
    return xp.atan2(v, u) * (xp.hypot(u, v) > min_speed)


class LawResult(NamedTuple):
    """What a law returns: psi_d = wrap(chi_d - beta)."""

    chi_d: Value           #: desired course [rad], not wrapped
    beta: Value            #: crab-angle compensation applied [rad]
    theta: Value           #: exponent of the field [-] (1: LOS shape, NaN: not a power law)
    state: GuidanceState   #: state after this evaluation


class LawInputs(NamedTuple):
    """
    What a law is given: the path quantities, its state and parameters, the measured motion.

    Floats for one ship, arrays of shape (N,) for a batch (JAX arrays in the compiled fleet):
    a law written with :func:`ship_common.xp.ops` of its inputs serves all three. The first
    six fields are what the built-in laws use; the measured state is there for the others
    (a speed-dependent lookahead, a yaw-rate term). NaN where the caller has no heading.
    """

    y_e: Value              #: cross-track error, eq. (6) [m]
    gamma_p: Value          #: path-tangential angle, eq. (2) [rad]
    beta_c: Value           #: crab angle of the chosen crab-angle source [rad]
    state: GuidanceState    #: the law's state before this evaluation
    params: GuidanceParams  #: the guidance's parameters
    dt: Value               #: integration step [s] (0 on the first evaluation, across a gap)
    x: Value = math.nan     #: measured position north [m]
    y: Value = math.nan     #: measured position east [m]
    psi: Value = math.nan   #: measured heading [rad]
    u: Value = math.nan     #: measured surge over ground [m/s]
    v: Value = math.nan     #: measured sway over ground [m/s], positive to starboard
    r: Value = math.nan     #: measured yaw rate [rad/s]
    chi: Value = math.nan   #: course over ground, psi + atan2(v, u) [rad], not wrapped
    U: Value = math.nan     #: speed over ground, hypot(u, v) [m/s]


LawFunction = Callable[[LawInputs], LawResult]


def law_vector_field(inputs: LawInputs) -> LawResult:
    """
    Paper eq. (13) with crab compensation (43): chi_d = gamma_p - sgn(y_e) atan((|y_e|/D)^th).

    theta(t, y_e) = theta_0 + theta_gain |y_e| (the paper: 1 + 0.4 |y_e|); beta = beta_c.
    """
    y_e, gamma_p, beta_c, state, params = inputs[:5]
    th = vector_field_theta(y_e, params.theta_0, params.theta_gain)
    return new_tuple(LawResult, (gamma_p - vector_field_angle(y_e, params.delta, th), beta_c,
                                 th, state))


def law_los(inputs: LawInputs) -> LawResult:
    """
    Proportional line of sight: chi_d = gamma_p - atan(y_e / Delta), beta = beta_c.

    Fossen (2011), Handbook of Marine Craft Hydrodynamics and Motion Control, Wiley
    (lookahead-based LOS steering); the paper's eq. (13) with theta = 1.
    """
    y_e, gamma_p, beta_c, state, params = inputs[:5]
    return LawResult(gamma_p - ops(y_e).atan(y_e / params.delta), beta_c, 1.0 + 0.0 * y_e,
                     state)


def law_ilos(inputs: LawInputs) -> LawResult:
    """
    Integral LOS (Borhaug, Pavlov and Pettersen 2008): psi_d = gamma_p - atan(Kp (y_e + k y_int)).

    Kp = 1/Delta, y_int' = Delta y_e / (Delta^2 + (y_e + kappa y_int)^2), forward Euler with
    this step's y_e; y_int restarts from 0 on a leg switch. Returned as the LOS course and the
    implied compensation beta = atan(Kp (y_e + kappa y_int)) - atan(y_e/Delta). beta_c is not
    used (the integral compensates the drift).
    """
    y_e, gamma_p, _, state, params, dt = inputs[:6]
    xp = ops(y_e)
    d, kappa = params.delta, params.ilos_kappa
    y_int = state.y_int
    y_int = y_int + dt * d * y_e / (d * d + (y_e + kappa * y_int) ** 2)
    los = xp.atan(y_e / d)
    beta = xp.atan((y_e + kappa * y_int) / d) - los
    return LawResult(gamma_p - los, beta, 1.0 + 0.0 * y_e, state._replace(y_int=y_int))


def law_alos(inputs: LawInputs) -> LawResult:
    """
    Adaptive LOS (Fossen, Pettersen and Galeazzi 2015): psi_d = gamma_p - b_hat - atan(y_e/D).

    beta_hat' = gamma Delta y_e / sqrt(Delta^2 + y_e^2), forward Euler with this step's y_e,
    projected onto [-alos_beta_max, alos_beta_max]; restarts from 0 on a leg switch. beta_c
    is not used (beta_hat estimates the crab angle).
    """
    y_e, gamma_p, _, state, params, dt = inputs[:6]
    xp = ops(y_e)
    d, bmax = params.delta, params.alos_beta_max
    b = state.beta_hat + dt * params.alos_gamma * d * y_e / xp.sqrt(d * d + y_e * y_e)
    b = xp.minimum(xp.maximum(b, -bmax), bmax)
    return LawResult(gamma_p - xp.atan(y_e / d), b, 1.0 + 0.0 * y_e,
                     state._replace(beta_hat=b))


def law_nelson(inputs: LawInputs) -> LawResult:
    """
    Nelson et al. (2007) straight-line vector field: chi_d = gamma_p - chi_inf (2/pi) atan(k y_e).

    Nelson, Barber, McLain and Beard, IEEE Trans. Robotics 23(3), the straight-line course
    field (their sliding-mode course loop is replaced by the suite's autopilot); beta = beta_c.
    """
    y_e, gamma_p, beta_c, state, params = inputs[:5]
    chi = params.nelson_chi_inf * (2.0 / math.pi) * ops(y_e).atan(params.nelson_k * y_e)
    return LawResult(gamma_p - chi, beta_c, math.nan + 0.0 * y_e, state)


#: The laws by ``guidance_law`` name.
LAWS: dict[str, LawFunction] = {
    'vector_field': law_vector_field,
    'los': law_los,
    'ilos': law_ilos,
    'alos': law_alos,
    'nelson': law_nelson,
}


def law_function(name: str) -> LawFunction:
    """
    Return the law called ``name``: a built-in (:data:`LAWS`) or a plugin's.

    :raises ParameterError: no such law, or a plugin of that name was refused (the reason,
        naming its distribution: :mod:`vf_guidance.plugins`)
    """
    law = LAWS.get(name)
    if law is None:
        law = plugins.plugin_laws().get(name)
    if law is None:
        raise ParameterError('guidance_law', plugins.refusal(name) or 'no law %r (laws: %s)'
                             % (name, ', '.join(law_names())))
    return law


def law_names() -> tuple[str, ...]:
    """Return every law's name: the built-ins (:data:`LAW_NAMES`), then the plugins' sorted."""
    return LAW_NAMES + plugins.plugin_law_names()


def is_plugin_law(name: str) -> bool:
    """Tell whether ``name`` is a law a plugin registered (not a built-in)."""
    return name not in LAWS and name in plugins.plugin_laws()


def crab_from_source(u: Value, v: Value, u_f: Value, v_f: Value, params: GuidanceParams,
                     dt: Value) -> tuple[Value, Value, Value]:
    """
    Crab angle of the chosen source [rad] and the low-pass state: (beta, u_f, v_f).

    ``measured``: atan2(v, u) (eq. 43); ``filtered``: atan2 of (u_f, v_f), the first-order
    low-pass u_f += (1 - exp(-dt/tau)) (u - u_f) [m/s], started at the first measurement (NaN
    before it); ``none``: 0.
    """
    src = params.crab_source
    if src == 'measured':
        return crab_angle(u, v, params.min_speed_for_crab), u_f, v_f
    if src == 'none':
        return 0.0 * u, u_f, v_f
    xp = ops(u)
    fresh = xp.isnan(u_f)
    a = 1.0 - xp.exp(-dt / params.crab_filter_tau)
    u0, v0 = xp.nan_to_num(u_f), xp.nan_to_num(v_f)
    u_f = fresh * u + (1.0 - fresh) * (u0 + a * (u - u0))
    v_f = fresh * v + (1.0 - fresh) * (v0 + a * (v - v0))
    return crab_angle(u_f, v_f, params.min_speed_for_crab), u_f, v_f


class GuidanceOutput(NamedTuple):
    """One evaluation of the guidance (floats, or arrays of shape (N,)); a named tuple."""

    y_e: Value     #: cross-track error, eq. (6) [m]
    theta: Value   #: exponent theta(t, y_e) [-] (1 for the LOS laws, NaN for nelson)
    chi_d: Value   #: desired course [rad], wrapped
    beta: Value    #: crab-angle compensation used [rad]
    psi_d: Value   #: desired heading, eq. (43) [rad], wrapped


def guidance(x: Value, y: Value, u: Value, v: Value, x_p: Value, y_p: Value, gamma_p: Value,
             state: GuidanceState, params: GuidanceParams, dt: Value, psi: Value = math.nan,
             r: Value = math.nan) -> tuple[GuidanceOutput, GuidanceState]:
    """
    Evaluate eq. (6), the crab-angle source and the chosen law; return output and new state.

    :param x: ship north [m]
    :param y: ship east [m]
    :param u: surge speed over ground [m/s]
    :param v: sway speed over ground [m/s], positive to starboard
    :param x_p: path-tangential origin north [m]
    :param y_p: path-tangential origin east [m]
    :param gamma_p: path-tangential angle [rad]
    :param state: the state returned by the previous call (or :func:`initial_guidance_state`)
    :param dt: time since the previous call [s], 0 on the first; the states integrate over
        :func:`integration_step` of it (frozen across a gap longer than max_integration_step)
    :param psi: measured heading [rad] (NaN: none; the law then gets NaN for psi and chi)
    :param r: measured yaw rate [rad/s] (NaN: none)
    """
    dt = integration_step(dt, params.max_integration_step)
    y_e = cross_track_error(x, y, x_p, y_p, gamma_p)
    y_int, beta_hat = state.y_int, state.beta_hat
    if params.reset_on_leg_switch:
        keep = 1.0 - (abs(wrap_to_pi(gamma_p - state.gamma_prev)) > params.leg_switch_angle)
        y_int, beta_hat = y_int * keep, beta_hat * keep
    beta_c, u_f, v_f = crab_from_source(u, v, state.u_f, state.v_f, params, dt)
    law = LAWS.get(params.guidance_law) or law_function(params.guidance_law)
    xp = ops(u)
    res = law(new_tuple(LawInputs, (
        y_e, gamma_p, beta_c, new_tuple(GuidanceState, (y_int, beta_hat, u_f, v_f, gamma_p)),
        params, dt, x, y, psi, u, v, r, psi + xp.atan2(v, u), xp.hypot(u, v))))
    chi_d = wrap_to_pi(res.chi_d)
    out = new_tuple(GuidanceOutput, (y_e, res.theta, chi_d, res.beta,
                                     wrap_to_pi(chi_d - res.beta)))
    return out, res.state


__all__ = ['CRAB_SOURCES', 'GuidanceOutput', 'GuidanceParams', 'GuidanceState', 'LAWS',
           'LAW_NAMES', 'LawFunction', 'LawInputs', 'LawResult', 'check_theta', 'crab_angle',
           'crab_from_source', 'cross_track_error', 'guidance', 'initial_guidance_state',
           'integration_step', 'is_plugin_law', 'law_alos', 'law_function', 'law_ilos',
           'law_los', 'law_names', 'law_nelson', 'law_vector_field', 'vector_field_angle',
           'vector_field_theta']
