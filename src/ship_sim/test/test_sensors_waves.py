"""Sensors and waves (ship_sim.sensors, ship_sim.waves): hand-derived values, seeded runs."""

import math

import numpy as np
import pytest

from ship_sim.sensors import (make_rng, NORMAL_DRAWS, observe, SeaModel, SensorParams,
                              UNIFORM_DRAWS, WAVE_DRAWS)
from ship_sim.waves import wave_step, WaveModel, WaveParams

DT = 0.1
CALM = WaveParams()
QUIET = np.zeros(NORMAL_DRAWS)
NO_LOSS = np.full(UNIFORM_DRAWS, 0.5)


def _sample(model, state, truth, normals=QUIET, uniforms=NO_LOSS):
    return observe(model, state, *truth, normals, uniforms)


def test_everything_is_off_by_default():
    assert not SensorParams().active and not CALM.active
    assert not SeaModel(SensorParams(), CALM, DT).active


def test_white_noise_and_bias_enter_with_their_standard_deviations():
    s = SensorParams(sensor_noise=True, gnss_position_std=0.01, gnss_position_bias_std=0.002,
                     gnss_velocity_std=0.003, compass_std_deg=0.5, compass_bias_std_deg=0.0,
                     gyro_rate_std_deg_s=0.2, gyro_bias_std_deg_s=0.0)
    model = SeaModel(s, CALM, DT)
    n = np.zeros(NORMAL_DRAWS)
    n[WAVE_DRAWS:] = [1.0, -2.0, 0.5, 0.0, 1.0, 0.0, 2.0, 0.0, -1.0, 0.0]
    # Heading 0: body = NED, so the GNSS velocity noise shows in u directly.
    obs, st = _sample(model, None, (10.0, 20.0, 0.0, 0.4, 0.0, 0.01), n)
    assert obs.meas.x == pytest.approx(10.0 + 0.01 + 0.002 * 0.5, abs=1e-15)
    assert obs.meas.y == pytest.approx(20.0 - 0.02, abs=1e-15)
    assert obs.meas.psi == pytest.approx(math.radians(1.0), abs=1e-15)
    assert obs.meas.r == pytest.approx(0.01 - math.radians(0.2), abs=1e-15)
    # The velocity over ground in NED is turned into the body with the measured heading.
    vn, ve = 0.4 + 0.003, 0.0
    c, sn = math.cos(obs.meas.psi), math.sin(obs.meas.psi)
    assert obs.meas.u == pytest.approx(c * vn + sn * ve, abs=1e-15)
    assert obs.meas.v == pytest.approx(-sn * vn + c * ve, abs=1e-15)
    assert obs.truth == (10.0, 20.0, 0.0, 0.4, 0.0, 0.01)
    assert obs.cov.position == pytest.approx(0.01 ** 2 + 0.002 ** 2, rel=1e-12)
    assert obs.cov.heading == pytest.approx(math.radians(0.5) ** 2, rel=1e-12)
    # The bias is Gauss-Markov: a = exp(-dt / tau), b = sigma sqrt(1 - a^2).
    n2 = np.zeros(NORMAL_DRAWS)
    n2[WAVE_DRAWS + 2] = 1.0
    obs2, _ = _sample(model, st, (10.0, 20.0, 0.0, 0.4, 0.0, 0.01), n2)
    a = math.exp(-DT / s.gnss_bias_time_constant)
    assert obs2.meas.x - 10.0 == pytest.approx(a * 0.001 + 0.002 * math.sqrt(1 - a * a),
                                               abs=1e-15)


def test_delay_delivers_the_sample_d_periods_old():
    model = SeaModel(SensorParams(sensor_delay=0.2), CALM, DT)
    assert model.delay_steps == 2 and model.active
    st, got = None, []
    for k in range(6):
        obs, st = _sample(model, st, (float(k), 0.0, 0.0, 0.4, 0.0, 0.0))
        got.append(obs.meas.x)
        assert obs.truth.x == float(k)
    assert got == [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]


def test_a_lost_gnss_sample_holds_the_last_fix_and_grows_its_covariance():
    s = SensorParams(gnss_loss_probability=0.5)
    model = SeaModel(s, CALM, DT)
    st = None
    obs, st = _sample(model, st, (0.0, 0.0, 0.0, 0.4, 0.0, 0.0), uniforms=np.array([0.5, 0.9]))
    assert not obs.gnss_lost and obs.cov.position == 0.0
    for k in (1, 2):
        obs, st = _sample(model, st, (0.04 * k, 0.0, 0.1 * k, 0.4, 0.0, 0.0),
                          uniforms=np.array([0.5, 0.1]))
        assert obs.gnss_lost and obs.meas.x == 0.0
        assert obs.meas.psi == pytest.approx(0.1 * k)          # the compass is not lost
        assert obs.cov.position == pytest.approx((k * DT * 0.4) ** 2, rel=1e-12)
    obs, st = _sample(model, st, (0.12, 0.0, 0.0, 0.4, 0.0, 0.0), uniforms=np.array([0.5, 0.9]))
    assert not obs.gnss_lost and obs.meas.x == 0.12


def test_outages_are_bursts_of_the_mean_duration():
    s = SensorParams(gnss_outage_rate=0.2, gnss_outage_mean_duration=2.0)
    model = SeaModel(s, CALM, DT)
    rng = make_rng(3)
    st, lost = None, []
    for _ in range(60_000):
        obs, st = observe(model, st, 0.0, 0.0, 0.0, 0.4, 0.0, 0.0, rng.standard_normal(
            NORMAL_DRAWS), rng.random(UNIFORM_DRAWS))
        lost.append(obs.gnss_lost)
    lost = np.array(lost)
    starts = np.count_nonzero(lost[1:] & ~lost[:-1])
    # Seeded, so deterministic; the expected values: 0.2 outages/s over 6,000 s of which a
    # share 0.2 * 2 / (1 + 0.2 * 2) is lost (about 860 bursts), bursts of 2 s mean.
    assert 800 < starts < 920
    assert starts / (len(lost) * DT * (1 - lost.mean())) == pytest.approx(0.2, rel=0.1)
    assert np.count_nonzero(lost) * DT / starts == pytest.approx(2.0, rel=0.1)


def test_wave_motion_has_the_rms_of_the_sea_state():
    w = WaveParams(wave_yaw_rms_deg=0.5, wave_sway_rms=0.01, wave_peak_period=0.8)
    model = WaveModel(w, DT)
    rng = make_rng(1)
    st, out = None, []
    for _ in range(100_000):
        m, st = wave_step(model, st, rng.standard_normal(WAVE_DRAWS))
        out.append(m)
    o = np.array(out)
    assert math.degrees(np.std(o[:, 0])) == pytest.approx(0.5, rel=0.03)
    assert np.std(o[:, 2]) == pytest.approx(0.01, rel=0.03)
    # r_w is the derivative of psi_w: the central difference agrees to O(dt^2) of w_0.
    central = (o[2:, 0] - o[:-2, 0]) / (2 * DT)
    assert np.corrcoef(central, o[1:-1, 1])[0, 1] > 0.9
    # The spectrum peaks at w_0 = 2 pi / 0.8 s.
    f = np.fft.rfftfreq(len(o), DT) * 2 * math.pi
    spec = np.abs(np.fft.rfft(o[:, 0])) ** 2
    smooth = np.convolve(spec, np.ones(501) / 501, mode='same')
    assert f[np.argmax(smooth)] == pytest.approx(2 * math.pi / 0.8, rel=0.05)


def test_drift_moves_the_ship_by_the_held_velocity():
    model = SeaModel(SensorParams(), WaveParams(drift_speed=0.1, drift_direction_deg=90.0), DT)
    st = None
    for k in range(11):
        obs, st = _sample(model, st, (0.0, 0.0, 0.0, 0.4, 0.0, 0.0))
    assert obs.truth.y == pytest.approx(0.1 * 10 * DT, abs=1e-12)
    assert obs.truth.x == pytest.approx(0.0, abs=1e-12)
    assert obs.truth.v == pytest.approx(0.1, abs=1e-12)     # drift to the east at psi = 0
