"""
The ship's sensors between the plant and ``/odom``: noise, bias, delay and dropouts (pure).

What the guidance and the autopilot receive is a :class:`Measured` made by :func:`observe` from
the true motion (the plant's low-frequency state plus the wave-induced motion of
:mod:`ship_sim.waves`), once per control period. The sim node and the in-process runner
(:mod:`ship_mission.closed_loop`) call the same function with the same draws of one seeded
``numpy.random.Generator`` (:func:`draw`), so that a run is reproducible bit for bit and the
ROS suite equals the runner. The draws are taken in a fixed number per sample whatever is on,
so that switching one effect on leaves every other effect's noise as it was (common random
numbers between the variants of a comparison).

Sensors (model scale; the defaults and their sources are in docs/sensors_and_waves.md):

* GNSS: position north/east = truth + white noise (``gnss_position_std``) + a first-order
  Gauss-Markov bias (``gnss_position_bias_std``, ``gnss_bias_time_constant``); velocity over
  ground in NED = truth + white noise (``gnss_velocity_std``), turned into the body frame
  with the measured heading, as a navigation computer does.
* Compass: heading = truth + white noise + Gauss-Markov bias.
* Rate gyro: yaw rate = truth + white noise + Gauss-Markov bias.

A Gauss-Markov bias b of standard deviation sigma and time constant tau is discretised exactly:
b_{k+1} = a b_k + sigma sqrt(1 - a^2) n_k, a = exp(-dt / tau), starting at sigma n_0.

Delay: every value delivered at t_k was measured at t_{k-d}, d = round(sensor_delay / dt)
(at most :data:`MAX_DELAY_STEPS`; the first d samples repeat the first measurement). The
message is stamped t_k, the time it is delivered.

Dropouts of the GNSS (position and velocity; compass and gyro are wired): single lost samples
with probability ``gnss_loss_probability``, and outages (bursts) that start at a rate of
``gnss_outage_rate`` per second and last a geometrically distributed number of samples of mean
``gnss_outage_mean_duration``. While the GNSS is lost, the last delivered fix is held (the
lockstep chain needs one /odom per step) and its covariance grows with its age (below).

Covariances (for ``/odom``): position variance sigma_p^2 + sigma_pb^2 + (age U)^2 with age the
time since the fix was measured beyond the delay and U the measured speed; heading
sigma_h^2 + sigma_hb^2; velocity sigma_v^2; yaw rate sigma_r^2 + sigma_rb^2. All zero when
the sensors are exact.
"""

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from ship_common.angles import wrap_to_pi
from ship_common.params import param, validate_fields
from ship_sim.waves import WAVE_DRAWS, wave_step, WaveModel, WaveParams, WaveState

#: Longest sensor delay in control periods (bounded state).
MAX_DELAY_STEPS = 100
#: Standard normal draws per sample: the waves', then GNSS position white 2, bias 2, velocity 2,
#: compass white 1, bias 1, gyro white 1, bias 1.
SENSOR_DRAWS = 10
NORMAL_DRAWS = WAVE_DRAWS + SENSOR_DRAWS
#: Uniform draws per sample: outage start/end, single loss.
UNIFORM_DRAWS = 2
#: Largest seed (ROS integer parameters are int64; numpy takes any non-negative int).
MAX_SEED = 2 ** 62


@dataclass(frozen=True)
class SensorParams:
    """Sensor keys of the ``ship_sim`` section; the noise defaults are model scale (1:100)."""

    seed: int = param(0, 'Seed of the sensor and wave random numbers (a run is reproducible '
                      'bit for bit from it)', '1', 0, MAX_SEED, read_only=True)
    sensor_noise: bool = param(False, 'Add the sensor noise (white plus bias) of the *_std '
                               'keys to /odom', read_only=True)
    gnss_position_std: float = param(0.0002, 'GNSS position white noise, each of north and '
                                     'east (RTK 0.02 m at full scale)', 'm', 0.0, 100.0,
                                     read_only=True)
    gnss_position_bias_std: float = param(0.0002, 'GNSS position bias (Gauss-Markov), each of '
                                          'north and east', 'm', 0.0, 100.0, read_only=True)
    gnss_bias_time_constant: float = param(60.0, 'Time constant of the GNSS position bias', 's',
                                           0.0, 1e6, low_open=True, read_only=True)
    gnss_velocity_std: float = param(0.005, 'GNSS velocity-over-ground white noise, each of '
                                     'north and east (0.05 m/s at full scale)', 'm/s', 0.0,
                                     10.0, read_only=True)
    compass_std_deg: float = param(0.02, 'Compass heading white noise', 'deg', 0.0, 30.0,
                                   read_only=True)
    compass_bias_std_deg: float = param(0.1, 'Compass heading bias (Gauss-Markov; fibre-optic '
                                        'gyrocompass 0.1 deg)', 'deg', 0.0, 30.0,
                                        read_only=True)
    compass_bias_time_constant: float = param(360.0, 'Time constant of the compass bias', 's',
                                              0.0, 1e6, low_open=True, read_only=True)
    gyro_rate_std_deg_s: float = param(0.002, 'Yaw-rate white noise (0.0002 deg/s at full '
                                       'scale)', 'deg/s', 0.0, 100.0, read_only=True)
    gyro_bias_std_deg_s: float = param(0.001, 'Yaw-rate bias (Gauss-Markov)', 'deg/s', 0.0,
                                       100.0, read_only=True)
    gyro_bias_time_constant: float = param(360.0, 'Time constant of the yaw-rate bias', 's',
                                           0.0, 1e6, low_open=True, read_only=True)
    sensor_delay: float = param(0.0, 'Age of every measurement when delivered (rounded to '
                                'whole control periods)', 's', 0.0, 100.0, read_only=True)
    gnss_loss_probability: float = param(0.0, 'Probability that one GNSS sample is lost', '1',
                                         0.0, 1.0, read_only=True)
    gnss_outage_rate: float = param(0.0, 'Rate at which GNSS outages (bursts of lost samples) '
                                    'start', '1/s', 0.0, 100.0, read_only=True)
    gnss_outage_mean_duration: float = param(1.0, 'Mean duration of a GNSS outage', 's', 0.0,
                                             1e4, low_open=True, read_only=True)

    def __post_init__(self) -> None:
        """Validate every field (finite, in range)."""
        validate_fields(self)

    @property
    def active(self) -> bool:
        """True when the sensors differ from the truth in any way."""
        return (self.sensor_noise or self.sensor_delay > 0.0 or self.gnss_loss_probability > 0.0
                or self.gnss_outage_rate > 0.0)

    @property
    def random(self) -> bool:
        """True when the seed changes the measurements (noise, GNSS losses or outages)."""
        return self.sensor_noise or self.gnss_loss_probability > 0.0 or self.gnss_outage_rate > 0.0


class Motion(NamedTuple):
    """Pose in NED and velocity over ground in the body frame: true or measured."""

    x: float      #: north [m]
    y: float      #: east [m]
    psi: float    #: heading [rad], wrapped
    u: float      #: surge over ground [m/s]
    v: float      #: sway over ground [m/s], starboard
    r: float      #: yaw rate [rad/s], clockwise


class Covariance(NamedTuple):
    """Variances of a :class:`Measured` (the diagonal of /odom's covariances)."""

    position: float   #: [m^2], each of north and east
    heading: float    #: [rad^2]
    velocity: float   #: [(m/s)^2], each of surge and sway
    yaw_rate: float   #: [(rad/s)^2]


class Measured(NamedTuple):
    """One sample: the true motion, what the sensors deliver, and their variances."""

    truth: Motion
    meas: Motion
    cov: Covariance
    gnss_lost: bool     #: the GNSS sample of this step was lost (the last fix is held)


class SeaModel:
    """Sensors and waves of one scenario at control period dt [s] (derived constants)."""

    def __init__(self, sensors: SensorParams, waves: WaveParams, dt: float) -> None:
        """
        Derive the discretised models; raise ValueError for a delay beyond MAX_DELAY_STEPS.

        :param dt: control period [s] (the sample period of every sensor)
        """
        self.s = sensors
        self.w = waves
        self.dt = dt
        self.waves = WaveModel(waves, dt) if waves.active else None
        self.delay_steps = int(round(sensors.sensor_delay / dt))
        if self.delay_steps > MAX_DELAY_STEPS:
            raise ValueError('sensor_delay %g s is %d control periods of %g s: at most %d'
                             % (sensors.sensor_delay, self.delay_steps, dt, MAX_DELAY_STEPS))
        on = 1.0 if sensors.sensor_noise else 0.0
        s = sensors
        self.white = (on * s.gnss_position_std, on * s.gnss_velocity_std,
                      on * math.radians(s.compass_std_deg),
                      on * math.radians(s.gyro_rate_std_deg_s))
        self.bias = tuple(_gauss_markov(on * sd, tau, dt) for sd, tau in (
            (s.gnss_position_bias_std, s.gnss_bias_time_constant),
            (math.radians(s.compass_bias_std_deg), s.compass_bias_time_constant),
            (math.radians(s.gyro_bias_std_deg_s), s.gyro_bias_time_constant)))
        self.p_start = 1.0 - math.exp(-s.gnss_outage_rate * dt)
        self.p_end = 1.0 - math.exp(-dt / s.gnss_outage_mean_duration)
        self.variance = Covariance(
            self.white[0] ** 2 + self.bias[0][2] ** 2, self.white[2] ** 2 + self.bias[1][2] ** 2,
            self.white[1] ** 2, self.white[3] ** 2 + self.bias[2][2] ** 2)

    @property
    def active(self) -> bool:
        """True when the sensors or the sea change anything."""
        return self.s.active or self.waves is not None


def _gauss_markov(sigma: float, tau: float, dt: float) -> tuple[float, float, float]:
    """Return (a, b, sigma) of b_{k+1} = a b_k + b n_k, stationary sigma."""
    a = math.exp(-dt / tau)
    return a, sigma * math.sqrt(1.0 - a * a), sigma


class SeaState(NamedTuple):
    """Everything the sensors and waves carry from one sample to the next (None: before)."""

    waves: WaveState | None
    bias: tuple[float, float, float, float]   #: GNSS north, east [m], compass [rad], gyro
    delayed: tuple[tuple[float, ...], ...]    #: raw samples not yet delivered, oldest first
    fix: tuple[float, float, float, float]    #: last delivered GNSS (x, y, v_n, v_e)
    fix_age: float                            #: its age beyond the delay [s]
    outage: bool                              #: a GNSS outage is on


def make_rng(seed: int) -> np.random.Generator:
    """Return the generator of a run's sensor and wave draws (PCG64 from ``seed``)."""
    return np.random.default_rng(int(seed))


def draw(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Take one sample's draws: (NORMAL_DRAWS standard normals, UNIFORM_DRAWS in [0, 1))."""
    return rng.standard_normal(NORMAL_DRAWS), rng.random(UNIFORM_DRAWS)


def true_motion(x: float, y: float, psi: float, u: float, v: float, r: float,
                wave: object | None) -> Motion:
    """
    Return the true motion: the plant's low-frequency motion plus the wave-induced one.

    :param x, y, psi, u, v, r: the plant's pose [m, rad] and velocity over ground [m/s, rad/s]
    :param wave: the :class:`ship_sim.waves.WaveMotion` of this sample, or None
    """
    if wave is None:
        return Motion(x, y, psi, u, v, r)
    c, s = math.cos(psi), math.sin(psi)
    vn, ve = wave.drift_vn, wave.drift_ve
    return Motion(x - s * wave.y_w + wave.drift_n, y + c * wave.y_w + wave.drift_e,
                  wrap_to_pi(psi + wave.psi_w), u + c * vn + s * ve,
                  v + wave.v_w - s * vn + c * ve, r + wave.r_w)


def observe(model: SeaModel, state: SeaState | None, x: float, y: float, psi: float, u: float,
            v: float, r: float, normals: np.ndarray, uniforms: np.ndarray
            ) -> tuple[Measured, SeaState]:
    """
    One sample of the sensors at t_k on the plant's motion, with this sample's draws.

    :param state: the state after the previous sample, None on the first
    :param x, y, psi: the plant's pose at t_k, NED [m, rad]
    :param u, v, r: the plant's velocity over ground at t_k, body frame [m/s, rad/s]
    :param normals: :data:`NORMAL_DRAWS` standard normal draws (:func:`draw`)
    :param uniforms: :data:`UNIFORM_DRAWS` draws in [0, 1)
    :returns: the sample (truth, measurement, variances) and the new state
    """
    wave = None
    wstate = None
    if model.waves is not None:
        wave, wstate = wave_step(model.waves, state.waves if state else None, normals)
    truth = true_motion(x, y, psi, u, v, r, wave)
    n = [float(a) for a in normals[WAVE_DRAWS:NORMAL_DRAWS]]
    (ap, bp, sp), (ah, bh, sh), (ar, br, sr) = model.bias
    if state is None:
        bias = (sp * n[2], sp * n[3], sh * n[7], sr * n[9])
    else:
        b = state.bias
        bias = (ap * b[0] + bp * n[2], ap * b[1] + bp * n[3], ah * b[2] + bh * n[7],
                ar * b[3] + br * n[9])
    wp, wv, wh, wr = model.white
    c, s = math.cos(truth.psi), math.sin(truth.psi)
    v_n, v_e = c * truth.u - s * truth.v, s * truth.u + c * truth.v
    raw = (truth.x + wp * n[0] + bias[0], truth.y + wp * n[1] + bias[1],
           v_n + wv * n[4], v_e + wv * n[5], truth.psi + wh * n[6] + bias[2],
           truth.r + wr * n[8] + bias[3])
    queue = (state.delayed if state else ()) + (raw,)
    if len(queue) > model.delay_steps:
        sample, queue = queue[0], queue[1:]
    else:
        sample = queue[0]          # the first d samples repeat the first measurement
    outage = bool(state.outage) if state else False
    outage = (uniforms[0] >= model.p_end) if outage else (uniforms[0] < model.p_start)
    lost = bool(outage or uniforms[1] < model.s.gnss_loss_probability)
    if lost and state is not None:
        fix, age = state.fix, state.fix_age + model.dt
    else:
        fix, age = sample[:4], 0.0
    psi_m = wrap_to_pi(sample[4])
    cm, sm = math.cos(psi_m), math.sin(psi_m)
    u_m, v_m = cm * fix[2] + sm * fix[3], -sm * fix[2] + cm * fix[3]
    meas = Motion(fix[0], fix[1], psi_m, u_m, v_m, sample[5])
    var = model.variance
    if age > 0.0:
        var = var._replace(position=var.position + (age * math.hypot(u_m, v_m)) ** 2)
    return (Measured(truth, meas, var, lost),
            SeaState(wstate, bias, queue, fix, age, outage))


class SeaSampler:
    """
    A run's sensors and sea: the model, its state and its seeded generator, one sample a step.

    The sim node and the in-process runner both measure each state through :meth:`sample`,
    once per control step in step order, so that the same seed gives the same draws.
    """

    def __init__(self, model: SeaModel, seed: int) -> None:
        """Start before the first sample, with the generator of ``seed``."""
        self.model = model
        self.rng = make_rng(seed)
        self.state: SeaState | None = None
        self.gnss_lost = 0      #: GNSS samples lost so far

    def sample(self, x: float, y: float, psi: float, u: float, v: float, r: float
               ) -> Measured:
        """Measure the plant's pose (NED) and velocity over ground (body) at the next step."""
        normals, uniforms = draw(self.rng)
        obs, self.state = observe(self.model, self.state, x, y, psi, u, v, r, normals,
                                  uniforms)
        self.gnss_lost += int(obs.gnss_lost)
        return obs
