"""
Sliding-mode heading autopilot on a Nomoto model (paper eqs. 20-24) and its reference filter.

NED notation: heading psi clockwise from North [rad], yaw rate r [rad/s], rudder delta [rad]
positive to starboard (a positive rudder turns the ship to starboard, K > 0 in eq. 20).

Nomoto model (20): T r_dot + r = K delta + b_0. Sliding variable (21) with wrapped error
psi~ = wrap(psi - psi_d)::

    s = r~ + 2 lambda psi~ + lambda^2 z,     z = integral of psi~ dt
    r_r = r - s,  r_r_dot = a_d - 2 lambda r~ - lambda^2 psi~                       (23)
    delta = (T r_r_dot + r_r - K_d s - eta tanh(s / phi)) / K                      (24)

tanh(s / phi) replaces sgn(s), as the paper does (phi = 1 there). The rudder is limited to
+-delta_max; z is not integrated while the rudder is saturated in the direction the integral
would push further (conditional integration), and is clamped to +-integral_limit.

psi_d, r_d = psi_d_dot and a_d = psi_d_ddot come from a third-order reference filter (Fossen
2011, ch. 10): psi_d''' = w^3 (psi_ref - psi_d) - (2 zeta + 1) w^2 r_d - (2 zeta + 1) w a_d,
with a wrapped input error and |r_d| <= ref_max_rate, so that a step in the guidance's
heading at a waypoint switch does not kick the rudder. The acceleration feed-forward T a_d / K
makes the kick scale with w^3: on the paper's straight legs w = 0.5 rad/s keeps the command's
change after a switch well short of the rudder limit (w = 1 drives it to saturation), at the
price of a larger cross-track error. A spline has no heading steps, so the curved scenario
uses w = 1 (docs/plant.md, Reference filter).

Gap rule (no jump after a gap): the filter and z integrate over the step dt only when dt <=
``max_integration_step``. A longer step (a pause of the guidance, an outage) is a gap: both
are frozen over it (the step integrates over 0 s) and integrate normally from the next step,
so that the command after a gap is the law's answer to the state it finds, not 600 s of
integral at once (z += 600 psi~ would reach its clamp in one step). The node never hands the
core such a step (a step beyond its ``max_step`` restarts the controller, see
heading_autopilot.node); the in-process runners and any other caller get the same rule here.

One ship or many: the functions take floats or numpy arrays (one element per run) through the
op namespace of :mod:`ship_common.xp`; branches on the state are written with ``where``.
"""

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

from heading_autopilot.wave_filter import notch_step, NotchState
from ship_common.integrate import sequence_rk4
from ship_common.limits import RUDDER_STOP_RAD, saturate
from ship_common.params import param, validate_fields
from ship_common.xp import new_tuple, ops, Ops

#: Most RK4 substeps one reference-filter step may take. The node bounds dt (its ``max_step``)
#: well below this; the core refuses a longer step instead of spinning for hours (a stamp far
#: ahead, e.g. a corrupt /odom, would ask for that many substeps).
MAX_FILTER_SUBSTEPS = 10_000


@dataclass(frozen=True)
class AutopilotParams:
    """Parameters of the autopilot core; gains default to the paper's (section 6)."""

    nomoto_k: float = param(0.19, 'Nomoto gain K of eq. (20), identified from the plant', '1/s',
                            0.0, 100.0, low_open=True)
    nomoto_t: float = param(8.9, 'Nomoto time constant T of eq. (20), identified from the plant',
                            's', 0.0, 1e4, low_open=True)
    k_d: float = param(0.4, 'Feedback gain K_d of eq. (24)', '1', 0.0, 1e3, low_open=True)
    eta: float = param(1.0, 'Switching gain eta of eq. (24)', 'rad/s', 0.0, 1e3)
    lam: float = param(0.1, 'Bandwidth lambda of the sliding surface, eq. (21)', 'rad/s',
                       0.0, 10.0, low_open=True)
    phi: float = param(1.0, 'Boundary layer phi of eta tanh(s / phi) in place of sgn(s)',
                       'rad/s', 0.0, 1e3, low_open=True)
    # At most the plant's rudder stop: the paper saturates the rudder at 35 deg, and the Esso
    # Osaka's servo (ship_sim) stops there too; a larger limit would only let the command run
    # past what the rudder can do, and the integral would wind up against the stop.
    delta_max: float = param(RUDDER_STOP_RAD, 'Rudder command limit, at most the rudder stop '
                             '(paper: 35 deg)', 'rad', 0.0, RUDDER_STOP_RAD, low_open=True)
    integral_limit: float = param(30.0, 'Clamp of the heading-error integral z of eq. (21)',
                                  'rad s', 0.0, 1e6, low_open=True)
    ref_omega: float = param(0.5, 'Natural frequency of the third-order reference filter',
                             'rad/s', 0.0, 100.0, low_open=True)
    ref_zeta: float = param(1.0, 'Relative damping of the reference filter', '1', 0.0, 10.0,
                            low_open=True)
    ref_max_rate: float = param(0.15, 'Limit of the reference heading rate r_d', 'rad/s', 0.0,
                                10.0, low_open=True)
    max_integration_step: float = param(
        1.0, 'Longest step the reference filter and the integral z integrate over; a longer '
        'one (a pause, an outage) is a gap over which they are frozen', 's', 0.0, 3600.0,
        low_open=True)
    wave_filter: str = param('none', 'Filter of the measured heading and yaw rate against '
                             'first-order waves (heading_autopilot.wave_filter)',
                             choices=('none', 'notch', 'notch_lowpass'))
    wave_filter_period: float = param(0.8, 'Wave filter: period of the notch, 2 pi / w_0 (the '
                                      "sea's peak encounter period)", 's', 0.0, 1000.0,
                                      low_open=True)
    wave_filter_depth: float = param(0.1, 'Wave filter: zeta_n of eq. (11.221), 0 is an '
                                     'infinitely deep notch', '1', 0.0, 10.0)
    wave_filter_width: float = param(1.0, 'Wave filter: zeta_d of eq. (11.221), the width of '
                                     'the notch', '1', 0.0, 10.0, low_open=True)
    wave_filter_cutoff: float = param(2.0, 'Wave filter notch_lowpass: corner of the '
                                      'first-order low-pass', 'rad/s', 0.0, 1000.0,
                                      low_open=True)

    def __post_init__(self) -> None:
        """Validate every field (finite, in range)."""
        validate_fields(self)


class ReferenceState(NamedTuple):
    """Third-order reference filter state: psi_d [rad], r_d [rad/s], a_d [rad/s^2]."""

    psi: Any
    r: Any
    a: Any


class AutopilotState(NamedTuple):
    """
    Controller state: the heading-error integral z [rad s], reference and wave filters.

    Named tuples, as :class:`ReferenceState`: cheap to make (once per step) and pytrees of JAX
    as they are.
    """

    z: Any = 0.0
    ref: ReferenceState | None = None
    wave: NotchState | None = None   #: the wave filter's (``wave_filter: notch``)


class AutopilotOutput(NamedTuple):
    """One controller step (a named tuple: cheap to make, once per step)."""

    delta_c: Any        #: rudder command, limited [rad]
    delta_u: Any        #: rudder command before the limit [rad]
    s: Any              #: sliding variable of eq. (21) [rad/s]
    psi_tilde: Any      #: wrapped heading error psi - psi_d [rad]
    psi_d: Any          #: filtered desired heading [rad]
    r_d: Any            #: desired yaw rate [rad/s]
    saturated: Any      #: the rudder command hit the limit (bool)


def reference_filter_step(ref: ReferenceState, psi_ref: Any, dt: float,
                          p: AutopilotParams, xp: Ops | None = None) -> ReferenceState:
    """
    Advance the third-order reference filter by dt [s].

    RK4 in substeps of at most 0.5 / ref_omega, so a fast filter stays stable at any control
    period; r_d is limited to +-ref_max_rate.

    :param xp: the op namespace of ``psi_ref`` when the caller has it
    :raises ValueError: dt is not finite, or needs more than MAX_FILTER_SUBSTEPS substeps
    """
    xp = xp or ops(psi_ref)
    w = p.ref_omega
    if ops(dt).traced:     # a traced step (compiled fleet): the same substeps, masked
        return _reference_filter_traced(ref, psi_ref, dt, p, xp)
    if not math.isfinite(dt):
        raise ValueError('reference filter: dt = %r s is not finite' % (dt,))
    if dt <= 0.0:
        return ref
    if dt * w / 0.5 > MAX_FILTER_SUBSTEPS:
        raise ValueError('reference filter: dt = %.6g s needs more than %d substeps at '
                         'ref_omega = %g rad/s; refused' % (dt, MAX_FILTER_SUBSTEPS, w))
    n = max(int(math.ceil(dt * w / 0.5)), 1)
    y = ref      # (psi_d, r_d, a_d): a named tuple is RK4's sequence form as it is
    for _ in range(n):
        y = _reference_substep(y, psi_ref, dt / n, p, xp)
    return new_tuple(ReferenceState, (xp.wrap_to_pi(y[0]), y[1], y[2]))


def _reference_substep(y: tuple[Any, Any, Any], psi_ref: Any, h: Any, p: AutopilotParams,
                       xp: Ops) -> tuple[Any, Any, Any]:
    """One RK4 substep of length h [s] of the reference filter, with the rate limit."""
    w, z2 = p.ref_omega, 2.0 * p.ref_zeta + 1.0
    # w^3, (2 zeta + 1) w^2 and (2 zeta + 1) w: the products the derivative starts with
    w3, z2w2, z2w = w ** 3, z2 * (w * w), z2 * w
    rmax = p.ref_max_rate
    clip, wrap, lo = xp.clip, xp.wrap_to_pi, -rmax

    def f(y: tuple[Any, Any, Any]) -> tuple[Any, Any, Any]:
        psi, r, a = y
        r = clip(r, lo, rmax)       # saturate(r, rmax), without a frame per call
        return r, a, w3 * wrap(psi_ref - psi) - z2w2 * r - z2w * a

    psi, r, a = sequence_rk4(3)(f, y, h)     # y is a tuple: RK4's sequence form
    limited = xp.abs(r) >= rmax
    r = xp.where(limited, xp.copysign(rmax, r), r)
    a = xp.where(limited & (a * r > 0.0), 0.0, a)
    return psi, r, a


def _reference_filter_traced(ref: ReferenceState, psi_ref: Any, dt: Any, p: AutopilotParams,
                             xp: Ops) -> ReferenceState:
    """
    :func:`reference_filter_step` for a traced dt: the same n = ceil(dt w / 0.5) substeps.

    The loop runs the most substeps a step within ``max_integration_step`` can need (the
    autopilot zeroes a longer one) and keeps the result of the first n; dt <= 0 keeps ref.
    """
    w = p.ref_omega
    n_max = max(int(math.ceil(p.max_integration_step * w / 0.5)), 1)
    n = xp.maximum(xp.ceil(dt * w / 0.5), 1.0)
    h = dt / n
    y = (ref.psi, ref.r, ref.a)
    for i in range(n_max):
        new = _reference_substep(y, psi_ref, h, p, xp)
        y = tuple(xp.where(i < n, b, a) for a, b in zip(y, new))
    out = (xp.wrap_to_pi(y[0]), y[1], y[2])
    return ReferenceState(*(xp.where(dt > 0.0, b, a) for a, b in zip(
        (ref.psi, ref.r, ref.a), out)))


def smc_law(psi: Any, r: Any, ref: ReferenceState, z: Any,
            p: AutopilotParams, xp: Ops | None = None) -> AutopilotOutput:
    """
    Evaluate eqs. (21)-(24) for a given reference and integral state (no state update).

    ``xp``: the op namespace of ``psi`` when the caller has it.
    """
    xp = xp or ops(psi)
    psi_d, r_d, a_d = ref
    psi_t = xp.wrap_to_pi(psi - psi_d)
    r_t = r - r_d
    lam = p.lam
    s = r_t + 2.0 * lam * psi_t + lam * lam * z
    r_r = r - s
    r_r_dot = a_d - 2.0 * lam * r_t - lam * lam * psi_t
    delta_u = (p.nomoto_t * r_r_dot + r_r - p.k_d * s - p.eta * xp.tanh(s / p.phi)) / p.nomoto_k
    delta_c = saturate(delta_u, p.delta_max, xp)
    return new_tuple(AutopilotOutput, (delta_c, delta_u, s, psi_t, psi_d, r_d, delta_c != delta_u))


def autopilot_step(state: AutopilotState, psi: Any, r: Any, psi_ref: Any, dt: float,
                   p: AutopilotParams) -> tuple[AutopilotOutput, AutopilotState]:
    """
    One autopilot step: filter the guidance heading, evaluate the SMC law, integrate.

    :param state: controller state; a fresh state starts the filter at the measured heading
    :param psi: measured heading [rad] (through the wave filter when ``wave_filter`` is on)
    :param r: measured yaw rate [rad/s] (likewise)
    :param psi_ref: desired heading from the guidance, eq. (43) [rad]
    :param dt: time since the previous step [s]; 0 on the first step; longer than
        ``p.max_integration_step``, a gap: the filter and z are frozen over it (gap rule)
    :returns: the output and the new state
    :raises ValueError: dt is not finite
    """
    xp = ops(psi)
    traced = ops(dt).traced          # the compiled fleet: dt is a value of the trace
    if traced:
        dt = xp.where(dt > p.max_integration_step, 0.0, dt)
    else:
        if not math.isfinite(dt):
            raise ValueError('reference filter: dt = %r s is not finite' % (dt,))
        if dt > p.max_integration_step:
            dt = 0.0
    wave = state.wave
    if p.wave_filter != 'none':
        psi, r, wave = notch_step(wave, psi, r, dt, 2.0 * math.pi / p.wave_filter_period,
                                  p.wave_filter_depth, p.wave_filter_width,
                                  p.wave_filter_cutoff if p.wave_filter == 'notch_lowpass'
                                  else 0.0)
    ref = state.ref if state.ref is not None else ReferenceState(xp.wrap_to_pi(psi), r, 0.0)
    ref = reference_filter_step(ref, psi_ref, dt, p, xp)
    out = smc_law(psi, r, ref, state.z, p, xp)
    z = state.z
    if traced or dt > 0.0:
        dz = out.psi_tilde * dt
        # dz > 0 lowers delta: skip it when the command is already at the lower limit, and
        # likewise the other way round.
        windup = ((out.delta_u > p.delta_max) & (dz < 0.0)) | (
            (out.delta_u < -p.delta_max) & (dz > 0.0))
        z_new = xp.where(windup, z, saturate(z + dz, p.integral_limit, xp))
        z = xp.where(dt > 0.0, z_new, z) if traced else z_new
    return out, new_tuple(AutopilotState, (z, ref, wave))     # every field
