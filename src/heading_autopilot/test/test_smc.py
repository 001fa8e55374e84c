"""Unit and closed-loop tests of the sliding-mode autopilot on a Nomoto plant."""

import math

import numpy as np
import pytest

from heading_autopilot.smc import (AutopilotParams, AutopilotState, ReferenceState,
                                   autopilot_step, reference_filter_step, smc_law)
from ship_common.params import ParameterError

P = AutopilotParams()


def nomoto_run(psi0_deg, psi_ref_deg, duration, K=0.19, T=8.9, b0=0.003, dt=0.1, p=P,
               bias_until=None, big_bias=0.0):
    """Closed loop on T r_dot + r = K delta + b0 (RK4 on the plant, rudder held per step)."""
    psi, r = math.radians(psi0_deg), 0.0
    st = AutopilotState()
    rows = []
    for k in range(int(round(duration / dt))):
        t = k * dt
        out, st = autopilot_step(st, psi, r, math.radians(psi_ref_deg), 0.0 if k == 0 else dt,
                                 p)
        bias = b0 + (big_bias if bias_until is not None and t < bias_until else 0.0)
        rows.append((t, psi, r, out.delta_c, out.s, st.z, out.saturated))

        def f(state):
            return np.array([state[1], (K * out.delta_c + bias - state[1]) / T])
        y = np.array([psi, r])
        k1 = f(y)
        k2 = f(y + 0.5 * dt * k1)
        k3 = f(y + 0.5 * dt * k2)
        k4 = f(y + dt * k3)
        psi, r = y + dt / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)
    return np.array(rows)


def test_heading_error_converges_exponentially_from_30_deg():
    run = nomoto_run(30.0, 0.0, 300.0)
    t, err = run[:, 0], np.degrees(np.abs(run[:, 1]))
    assert np.all(np.abs(run[:, 3]) <= P.delta_max + 1e-12)
    # Below 1 deg within 80 s and 0.05 deg within 200 s, with a bias b0 to reject.
    assert np.max(err[t >= 80.0]) < 1.0
    assert np.max(err[t >= 200.0]) < 0.05
    # Exponential envelope: the peak error over each 40 s window falls by a factor >= 3.
    peaks = [np.max(err[(t >= a) & (t < a + 40.0)]) for a in (40.0, 80.0, 120.0, 160.0)]
    for a, b in zip(peaks, peaks[1:]):
        assert b < a / 3.0


def test_integral_action_removes_the_rudder_bias():
    run = nomoto_run(0.0, 0.0, 400.0, b0=0.003)
    # Steady state: K delta + b0 = 0, delta = -b0 / K = -0.905 deg.
    assert math.degrees(run[-1, 3]) == pytest.approx(-math.degrees(0.003 / 0.19), abs=0.01)
    assert abs(math.degrees(run[-1, 1])) < 0.01
    assert abs(math.degrees(run[-1, 1])) < 0.01


def test_no_windup_after_a_long_saturation():
    # A sluggish ship (true K = 0.03 against the model's 0.19) turning 150 deg: the rudder is
    # saturated for about two minutes while the heading error keeps its sign.
    run = nomoto_run(150.0, 0.0, 600.0, K=0.03, b0=0.0)
    t, psi, z, sat = run[:, 0], np.degrees(run[:, 1]), run[:, 5], run[:, 6]
    assert np.sum(sat) * 0.1 > 60.0                   # saturated for over a minute
    # The integral did not wind up while saturated (unprotected it would reach ~150 rad s).
    assert np.max(np.abs(z[sat > 0])) < 1.0
    # So the heading arrives without a windup overshoot and settles.
    assert np.min(psi) > -10.0
    assert np.max(np.abs(psi[t > 450.0])) < 0.5


def test_heading_differences_are_wrapped():
    ref = ReferenceState(math.radians(-179.0), 0.0, 0.0)
    out = smc_law(math.radians(179.0), 0.0, ref, 0.0, P)
    assert out.psi_tilde == pytest.approx(math.radians(-2.0))
    assert out.delta_c > 0.0           # turn to starboard through 180, the short way


def test_reference_filter_smooths_a_heading_step():
    # A 30 deg step of the guidance heading, as at a waypoint switch, ship on course.
    run = nomoto_run(0.0, 30.0, 300.0, b0=0.0)
    cmds = np.degrees(run[:, 3])
    # The command rises over several steps instead of jumping to the limit.
    assert 5.0 < cmds[1] < 20.0
    assert np.all(np.isfinite(cmds))
    assert np.degrees(run[-1, 1]) == pytest.approx(30.0, abs=0.05)
    # The same step through a nearly transparent filter kicks the rudder to the limit at once.
    fast = nomoto_run(0.0, 30.0, 300.0, b0=0.0, p=AutopilotParams(ref_omega=20.0,
                                                                  ref_max_rate=10.0))
    assert np.degrees(fast[1, 3]) == pytest.approx(35.0)
    assert np.all(np.isfinite(fast[:, 3]))


def test_reference_rate_is_limited():
    st = AutopilotState(ref=ReferenceState(0.0, 0.0, 0.0))
    rates = []
    for _ in range(600):
        _, st = autopilot_step(st, st.ref.psi, st.ref.r, math.radians(170.0), 0.1, P)
        rates.append(st.ref.r)
    assert max(np.abs(rates)) == pytest.approx(P.ref_max_rate)
    assert math.degrees(st.ref.psi) == pytest.approx(170.0, abs=0.01)


def test_reference_filter_ignores_zero_dt():
    ref = ReferenceState(0.1, 0.01, 0.0)
    assert reference_filter_step(ref, 1.0, 0.0, P) is ref


@pytest.mark.parametrize('name, value', [('k_d', 0.0), ('lam', float('nan')),
                                         ('nomoto_k', -0.1), ('delta_max', float('inf')),
                                         ('delta_max', math.radians(35.0) + 1e-9)])
def test_bad_parameters_refused(name, value):
    with pytest.raises(ParameterError, match=name):
        AutopilotParams(**{name: value})


def test_delta_max_stops_at_the_rudder_stop_of_35_deg():
    assert AutopilotParams(delta_max=math.radians(35.0)).delta_max == math.radians(35.0)
    with pytest.raises(ParameterError, match=r'delta_max: must be <= 0.610865'):
        AutopilotParams(delta_max=math.radians(40.0))


@pytest.mark.parametrize('dt', [1e5, float('inf'), float('nan')])
def test_an_absurd_step_is_refused_not_substepped(dt):
    # 2e9 s once asked the filter for ~2e9 substeps (hours); 1e5 s for 1e5. The core refuses
    # anything past MAX_FILTER_SUBSTEPS (10,000: dt = 10,000 s at ref_omega = 0.5 rad/s).
    ref = ReferenceState(0.1, 0.0, 0.0)
    with pytest.raises(ValueError, match='reference filter: dt'):
        reference_filter_step(ref, 1.0, dt, P)
    if math.isfinite(dt):
        # autopilot_step: a gap (longer than max_integration_step), frozen (the gap rule)
        _, st = autopilot_step(AutopilotState(ref=ref), 0.1, 0.0, 1.0, dt, P)
        assert st.ref == ref
    else:
        with pytest.raises(ValueError, match='reference filter: dt'):
            autopilot_step(AutopilotState(ref=ref), 0.1, 0.0, 1.0, dt, P)


def test_the_longest_accepted_step_is_still_computed():
    p = AutopilotParams(max_integration_step=3600.0)
    out, st = autopilot_step(AutopilotState(), 0.0, 0.0, 0.5, 3600.0, p)
    assert math.isfinite(out.delta_c) and st.ref.psi == pytest.approx(0.5, abs=1e-6)
