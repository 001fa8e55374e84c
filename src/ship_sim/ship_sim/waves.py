"""
First-order wave-induced yaw and sway, and a slowly varying wave drift (pure, seeded by draws).

Fossen (2011, Handbook of Marine Craft Hydrodynamics and Motion Control, sec. 8.2.1) models the
first-order (wave-frequency) motion of a ship as the response of a linear second-order system to
white noise, superposed on the low-frequency motion of the manoeuvring model::

    h(s) = K_w s / (s^2 + 2 lambda w_0 s + w_0^2)                                  (8.90)
    x1_dot = x2,   x2_dot = -w_0^2 x1 - 2 lambda w_0 x2 + K_w w,   y = x2

with w_0 = 2 pi / T_p the peak (encounter) frequency and lambda the relative damping that
sets the width of the spectrum. Driven by white noise w, the output y = x2 has no derivative
of finite variance (y_dot has a white component), yet an autopilot reads the wave-induced yaw
rate: here w is white noise through a first-order low-pass of corner w_c = 2 w_0
(:data:`NOISE_CORNER`), which leaves the spectrum near its peak nearly as it was, makes it
fall off above the peak as ocean wave spectra do (psi_w's spectrum as w^-4 beyond w_c), and
gives
y_dot = -w_0^2 x1 - 2 lambda w_0 x2 + K_w xi a finite variance. K_w is set from the RMS the
sea state gives (sigma^2 = the stationary variance of x2, from the Lyapunov equation). One
such system gives the wave-induced yaw angle psi_w [rad] and its rate r_w, a second one the
wave-induced sway displacement y_w [m] (along the body's y axis, to starboard) and its
velocity v_w, with the same w_0 and lambda. The systems are discretised exactly over the
control period (Van Loan's method: x_{k+1} = Phi x_k + sqrt(Q_d) n_k, n_k standard normal
draws) and start in their stationary distribution.

The second-order drift (slowly varying) is a velocity in NED that moves the ship as a current
does in this plant (whose hydrodynamics see the velocity through the water only): a mean of
``drift_speed`` toward ``drift_direction_deg`` plus, on each of north and east, a first-order
Gauss-Markov fluctuation of standard deviation ``drift_speed_std`` and time constant
``drift_time_constant``. The ship's displacement by the drift is integrated exactly for the
velocity held over each period.

Every parameter is off (0) by default. The moderate sea of ``paper_straight_sea`` and where its
numbers come from are in docs/sensors_and_waves.md.
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ship_common.params import param, validate_fields

#: Standard normal draws one wave step takes (yaw 3, sway 3, drift 2).
WAVE_DRAWS = 8
#: Corner frequency of the low-pass that band-limits the white noise, in units of w_0.
NOISE_CORNER = 2.0


@dataclass(frozen=True)
class WaveParams:
    """Sea-state keys of the ``ship_sim`` section (all off by default); model scale."""

    wave_yaw_rms_deg: float = param(0.0, 'RMS of the first-order wave-induced yaw angle (0: '
                                    'no waves)', 'deg', 0.0, 30.0, read_only=True)
    wave_sway_rms: float = param(0.0, 'RMS of the first-order wave-induced sway displacement',
                                 'm', 0.0, 10.0, read_only=True)
    wave_peak_period: float = param(0.8, 'Peak (encounter) period T_p of the wave spectrum, '
                                    'w_0 = 2 pi / T_p', 's', 0.0, 1000.0, low_open=True,
                                    read_only=True)
    wave_damping: float = param(0.1, 'Relative damping lambda of the wave response (width of '
                                'the spectrum)', '1', 0.0, 1.0, low_open=True, read_only=True)
    drift_speed: float = param(0.0, 'Mean wave drift velocity (moves the ship as a current '
                               'does)', 'm/s', 0.0, 5.0, read_only=True)
    drift_direction_deg: float = param(90.0, 'Direction the drift moves the ship toward, '
                                       'clockwise from North', 'deg', -360.0, 360.0,
                                       read_only=True)
    drift_speed_std: float = param(0.0, 'Standard deviation of the drift fluctuation on north '
                                   'and on east', 'm/s', 0.0, 5.0, read_only=True)
    drift_time_constant: float = param(10.0, 'Time constant of the drift fluctuation', 's',
                                       0.0, 1e6, low_open=True, read_only=True)

    def __post_init__(self) -> None:
        """Validate every field (finite, in range)."""
        validate_fields(self)

    @property
    def active(self) -> bool:
        """True when any wave-induced motion or drift is on."""
        return (self.wave_yaw_rms_deg > 0.0 or self.wave_sway_rms > 0.0
                or self.drift_speed > 0.0 or self.drift_speed_std > 0.0)

    @property
    def random(self) -> bool:
        """True when the seed changes the sea (waves or a fluctuating drift; a steady one not)."""
        return (self.wave_yaw_rms_deg > 0.0 or self.wave_sway_rms > 0.0
                or self.drift_speed_std > 0.0)


def second_order_wave(sigma: float, w0: float, lam: float, dt: float
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """
    Exact discretisation of eq. (8.90) driven by band-limited noise, output RMS ``sigma``.

    States (x1, x2 = the output, xi = the noise through 1 / (1 + s / w_c)), w_c =
    NOISE_CORNER w_0; the gain K_w is set so that the stationary variance of x2 is sigma^2.

    :returns: (Phi (3, 3), a square root of Q_d over dt, a square root of P_inf, the row c
        with x2_dot = c x): transition, process noise and stationary covariance factors (zeros
        for sigma = 0)
    """
    # scipy only here, where a sea is set up: every node and tool imports this module, and
    # scipy.linalg costs them 0.1-0.2 s of CPU at each start.
    from scipy.linalg import expm, solve_continuous_lyapunov
    wc = NOISE_CORNER * w0
    a = np.array([[0.0, 1.0, 0.0], [-w0 * w0, -2.0 * lam * w0, 1.0], [0.0, 0.0, -wc]])
    b = np.array([[0.0], [0.0], [wc]])
    unit = solve_continuous_lyapunov(a, -b @ b.T)       # with K_w = 1
    k_w = sigma / math.sqrt(unit[1, 1]) if sigma > 0.0 else 0.0
    a[1, 2] = k_w
    m = np.zeros((6, 6))
    m[:3, :3] = -a
    m[:3, 3:] = b @ b.T
    m[3:, 3:] = a.T
    e = expm(m * dt)
    phi = e[3:, 3:].T
    qd = phi @ e[:3, 3:]
    rate = a[1].copy()
    if sigma == 0.0:
        return phi, np.zeros((3, 3)), np.zeros((3, 3)), rate
    return phi, _sqrt_psd(qd), _sqrt_psd(solve_continuous_lyapunov(a, -b @ b.T)), rate


def _sqrt_psd(q: np.ndarray) -> np.ndarray:
    """Return a square root L (L L^T = q) of a symmetric positive semi-definite matrix."""
    vals, vecs = np.linalg.eigh(0.5 * (q + q.T))
    return vecs * np.sqrt(np.maximum(vals, 0.0))


def _floats(arrays: tuple[np.ndarray, ...]) -> tuple:
    """Return the arrays of :func:`second_order_wave` as tuples of floats."""
    return tuple(tuple(tuple(float(v) for v in row) for row in a) if a.ndim == 2
                 else tuple(float(v) for v in a) for a in arrays)


class WaveModel:
    """The discretised wave and drift models of one :class:`WaveParams` at period dt [s]."""

    def __init__(self, p: WaveParams, dt: float) -> None:
        """Discretise both second-order systems and the drift fluctuation over dt."""
        self.p = p
        self.dt = dt
        w0 = 2.0 * math.pi / p.wave_peak_period
        self.yaw = _floats(second_order_wave(math.radians(p.wave_yaw_rms_deg), w0,
                                             p.wave_damping, dt))
        self.sway = _floats(second_order_wave(p.wave_sway_rms, w0, p.wave_damping, dt))
        self.drift_a = math.exp(-dt / p.drift_time_constant)
        self.drift_b = p.drift_speed_std * math.sqrt(1.0 - self.drift_a ** 2)
        beta = math.radians(p.drift_direction_deg)
        self.drift_mean = (p.drift_speed * math.cos(beta), p.drift_speed * math.sin(beta))


class WaveState(NamedTuple):
    """Wave and drift state after a step."""

    yaw: tuple[float, float, float]     #: (x1, x2 = psi_w [rad], xi) of the yaw system
    sway: tuple[float, float, float]    #: (x1, x2 = y_w [m], xi) of the sway system
    drift_v: tuple[float, float]    #: drift fluctuation (north, east) [m/s]
    drift_offset: tuple[float, float]   #: displacement by the drift so far (north, east) [m]
    drift_held: tuple[float, float]     #: drift velocity held over the last period [m/s]


class WaveMotion(NamedTuple):
    """The wave-induced motion at one sample, superposed on the plant's."""

    psi_w: float      #: yaw angle [rad]
    r_w: float        #: yaw rate [rad/s]
    y_w: float        #: sway displacement along body y [m]
    v_w: float        #: sway velocity [m/s]
    drift_n: float    #: displacement by the drift, north [m]
    drift_e: float    #: displacement by the drift, east [m]
    drift_vn: float   #: drift velocity now, north [m/s]
    drift_ve: float   #: drift velocity now, east [m/s]


def _mv(m: tuple[tuple[float, ...], ...], v: tuple[float, ...]) -> tuple[float, ...]:
    """Matrix times vector on floats (3 x 3: numpy's per-call cost would dominate)."""
    return tuple(sum(a * b for a, b in zip(row, v)) for row in m)


def _gen(sys: tuple, x: tuple[float, ...] | None, n: tuple[float, ...]) -> tuple[float, ...]:
    """One step of a discretised wave system (x None: a stationary start)."""
    phi, lq, lp, _ = sys
    if x is None:
        return _mv(lp, n)
    return tuple(a + b for a, b in zip(_mv(phi, x), _mv(lq, n)))


def wave_step(model: WaveModel, state: WaveState | None, draws: np.ndarray
              ) -> tuple[WaveMotion, WaveState]:
    """
    Advance the waves and the drift to the next sample (the first: a stationary start).

    :param state: the state of the previous sample, None for the first
    :param draws: :data:`WAVE_DRAWS` standard normal draws
    :returns: the wave-induced motion at this sample and the new state
    """
    d = [float(v) for v in draws[:WAVE_DRAWS]]
    dt = model.dt
    yaw = _gen(model.yaw, state.yaw if state else None, tuple(d[0:3]))
    sway = _gen(model.sway, state.sway if state else None, tuple(d[3:6]))
    mn, me = model.drift_mean
    if state is None:
        fv = (model.p.drift_speed_std * d[6], model.p.drift_speed_std * d[7])
        offset = (0.0, 0.0)
    else:
        fv = (model.drift_a * state.drift_v[0] + model.drift_b * d[6],
              model.drift_a * state.drift_v[1] + model.drift_b * d[7])
        held = state.drift_held
        offset = (state.drift_offset[0] + held[0] * dt, state.drift_offset[1] + held[1] * dt)
    vel = (mn + fv[0], me + fv[1])
    rate = _mv((model.yaw[3],), yaw)[0], _mv((model.sway[3],), sway)[0]   # x2_dot = c x
    motion = WaveMotion(yaw[1], rate[0], sway[1], rate[1], offset[0], offset[1], vel[0],
                        vel[1])
    return motion, WaveState(yaw, sway, fv, offset, vel)
