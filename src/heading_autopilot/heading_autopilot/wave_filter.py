"""
Wave filter of the autopilot: a notch on the measured heading and yaw rate (pure).

A marine autopilot should not answer the first-order wave-induced yaw: it cannot change the
ship's course at the wave frequency and only wears the steering gear (Fossen 2011, sec. 11.3.4,
"notch filter"; Balchen et al. 1976). This filter removes the band around the wave's peak
frequency w_0 = 2 pi / T_p from the heading and the yaw rate before the sliding-mode law sees
them::

    h_n(s) = (s^2 + 2 zeta_n w_0 s + w_0^2) / (s^2 + 2 zeta_d w_0 s + w_0^2)        (11.221)

with zeta_n < zeta_d: the depth of the notch (zeta_n / zeta_d at w_0) and its width (zeta_d),
optionally cascaded with a first-order low-pass 1 / (1 + s / w_f) (``notch_lowpass``: Fossen's
"cascaded notch and low-pass filter", eq. 11.223), which also removes the wave content above
the notch; the SMC's gain on the yaw rate, (2 lambda T + K_d) / K = 11.5 rad per rad/s with the
paper's gains, makes that content cost rudder.
Its gain is 1 at low frequency (and at high frequency), so the steady heading is untouched;
the phase lag near the path-following bandwidth (0.1 rad/s, two orders of magnitude below
w_0 at model scale) is small. Discretised with the bilinear transform pre-warped at w_0 (the
notch sits exactly at w_0 for any period) and run in direct form II transposed; the heading is
filtered unwrapped (its increments wrapped), the output wrapped again. The first sample
starts the filter at rest at its input.

One ship or many: floats or numpy arrays through :mod:`ship_common.xp`.
"""

import math
from typing import Any, NamedTuple

from ship_common.xp import ops


class NotchState(NamedTuple):
    """Filter memory: the unwrapped heading and both biquads' two delays."""

    psi_raw: Any                #: last measured heading, wrapped [rad]
    psi_unwrapped: Any          #: its unwrapped value [rad]
    r_raw: Any                  #: last measured yaw rate [rad/s]
    psi_z: tuple[Any, Any] | None   #: delays of the heading biquad (None: at rest at the last)
    r_z: tuple[Any, Any] | None     #: delays of the yaw-rate biquad
    #: the low-pass's last (inputs psi, r; outputs psi, r), None before its first step
    psi_lp: tuple[Any, Any, Any, Any] | None = None


def notch_coefficients(w0: float, zeta_n: float, zeta_d: float, dt: float
                       ) -> tuple[float, float, float, float, float]:
    """
    Bilinear transform of eq. (11.221) pre-warped at w0 [rad/s] over dt [s].

    :returns: (b0, b1, b2, a1, a2), a0 = 1
    :raises ValueError: w0 at or beyond the Nyquist frequency pi / dt
    """
    if not w0 * dt < math.pi:
        raise ValueError('wave filter: w_0 = %.4g rad/s is at or beyond the Nyquist frequency '
                         '%.4g rad/s of dt = %g s' % (w0, math.pi / dt, dt))
    k = w0 / math.tan(0.5 * w0 * dt)
    kk, ww = k * k, w0 * w0
    a0 = kk + 2.0 * zeta_d * w0 * k + ww
    return ((kk + 2.0 * zeta_n * w0 * k + ww) / a0, 2.0 * (ww - kk) / a0,
            (kk - 2.0 * zeta_n * w0 * k + ww) / a0, 2.0 * (ww - kk) / a0,
            (kk - 2.0 * zeta_d * w0 * k + ww) / a0)


def _rest(c: tuple[float, ...], x: Any) -> tuple[Any, Any]:
    """Delays of a biquad at rest at a constant input x (output x)."""
    b0, b1, b2, a1, a2 = c
    return ((1.0 - b0) * x, (b2 - a2) * x)


def _biquad(c: tuple[float, ...], z: tuple[Any, Any], x: Any) -> tuple[Any, tuple[Any, Any]]:
    b0, b1, b2, a1, a2 = c
    y = b0 * x + z[0]
    return y, (b1 * x - a1 * y + z[1], b2 * x - a2 * y)


def lowpass_coefficient(wf: float, dt: float) -> tuple[float, float]:
    """Bilinear transform of 1 / (1 + s / wf) over dt: y_k = g (x_k + x_{k-1}) + a y_{k-1}."""
    k = 2.0 / dt
    return wf / (k + wf), (k - wf) / (k + wf)


def notch_step(state: NotchState | None, psi: Any, r: Any, dt: float, w0: float,
               zeta_n: float, zeta_d: float, wf: float = 0.0) -> tuple[Any, Any, NotchState]:
    """
    Filter one heading [rad] and yaw-rate [rad/s] sample; dt [s] since the previous one.

    :param state: None on the first sample: the filter starts at rest at it; a sample with
        dt = 0 passes unfiltered and leaves the state
    :param wf: corner of the cascaded low-pass [rad/s] (0: none)
    :returns: (filtered heading, wrapped [rad], filtered yaw rate [rad/s], new state)
    """
    xp = ops(psi)
    if state is None:
        return psi, r, NotchState(psi, psi, r, None, None)
    if dt <= 0.0:
        return psi, r, state
    c = notch_coefficients(w0, zeta_n, zeta_d, dt)
    pz = state.psi_z if state.psi_z is not None else _rest(c, state.psi_unwrapped)
    rz = state.r_z if state.r_z is not None else _rest(c, state.r_raw)
    unwrapped = state.psi_unwrapped + xp.wrap_to_pi(psi - state.psi_raw)
    psi_n, psi_z = _biquad(c, pz, unwrapped)
    r_n, r_z = _biquad(c, rz, r)
    if wf <= 0.0:
        return xp.wrap_to_pi(psi_n), r_n, NotchState(psi, unwrapped, r, psi_z, r_z)
    g, a = lowpass_coefficient(wf, dt)
    # The low-pass on the notch's output: its last input and output (at rest at the start).
    prev_in = state.psi_lp
    if prev_in is None:
        prev_in = (state.psi_unwrapped, state.r_raw, state.psi_unwrapped, state.r_raw)
    psi_f = g * (psi_n + prev_in[0]) + a * prev_in[2]
    r_f = g * (r_n + prev_in[1]) + a * prev_in[3]
    return (xp.wrap_to_pi(psi_f), r_f,
            NotchState(psi, unwrapped, r, psi_z, r_z, (psi_n, r_n, psi_f, r_f)))
