"""The autopilot's wave filter (heading_autopilot.wave_filter): gains derived by hand."""

import math

import numpy as np
import pytest

from heading_autopilot.smc import AutopilotParams, AutopilotState, autopilot_step
from heading_autopilot.wave_filter import notch_coefficients, notch_step

W0 = 2 * math.pi / 0.8
DT = 0.1


def _gain(w, wf=0.0, zeta_n=0.1, zeta_d=1.0, offset=0.0):
    st, out = None, []
    for k in range(4000):
        x = offset + 0.01 * math.sin(w * k * DT)
        p, r, st = notch_step(st, x, x, 0.0 if k == 0 else DT, W0, zeta_n, zeta_d, wf)
        out.append((p, r))
    o = np.array(out[2000:])
    return np.std(o[:, 0]) / (0.01 / math.sqrt(2)), np.std(o[:, 1]) / (0.01 / math.sqrt(2))


def test_the_notch_has_gain_zeta_n_over_zeta_d_at_w0_and_one_at_dc():
    # Pre-warped bilinear transform: |h(j w0)| = zeta_n / zeta_d exactly at w0.
    b0, b1, b2, a1, a2 = notch_coefficients(W0, 0.1, 1.0, DT)
    z = np.exp(1j * W0 * DT)
    h = (b0 + b1 / z + b2 / z ** 2) / (1 + a1 / z + a2 / z ** 2)
    assert abs(h) == pytest.approx(0.1, rel=1e-9)
    assert (b0 + b1 + b2) / (1 + a1 + a2) == pytest.approx(1.0, rel=1e-12)
    g_psi, g_r = _gain(W0)
    assert g_psi == pytest.approx(0.1, rel=0.02) and g_r == pytest.approx(0.1, rel=0.02)
    assert _gain(0.05)[0] == pytest.approx(1.0, rel=0.02)


def test_the_lowpass_halves_the_power_at_its_corner():
    # 1 / (1 + s / wf), bilinear (not pre-warped): at wf = 0.2 rad/s, dt = 0.1 s, the warp is
    # below 1e-3; the notch's gain there is 1 within 1e-3.
    assert _gain(0.2, wf=0.2)[1] == pytest.approx(1 / math.sqrt(2), rel=0.01)


def test_the_heading_is_filtered_across_the_wrap():
    # A heading oscillating around 180 deg crosses +-pi every period: the output stays near
    # pi instead of jumping to 0.
    st = None
    for k in range(400):
        psi = math.atan2(math.sin(math.pi + 0.01 * math.sin(W0 * k * DT)),
                         math.cos(math.pi + 0.01 * math.sin(W0 * k * DT)))
        p, _, st = notch_step(st, psi, 0.0, 0.0 if k == 0 else DT, W0, 0.1, 1.0)
        assert abs(abs(p) - math.pi) < 0.02


def test_the_filter_is_off_by_default_and_refuses_a_notch_beyond_nyquist():
    p = AutopilotParams()
    assert p.wave_filter == 'none'
    out, st = autopilot_step(AutopilotState(), 0.1, 0.0, 0.2, 0.0, p)
    assert st.wave is None
    fast = AutopilotParams(wave_filter='notch', wave_filter_period=0.15)
    _, st = autopilot_step(AutopilotState(), 0.1, 0.0, 0.2, 0.0, fast)
    with pytest.raises(ValueError, match='Nyquist'):
        autopilot_step(st, 0.1, 0.0, 0.2, DT, fast)
