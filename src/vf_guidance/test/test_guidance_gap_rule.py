"""
No jump after a gap: every law with state, frozen across a 600 s pause (the gap rule).

The ship holds a steady state 3 m to starboard of a northbound line with a crab angle (sway
0.05 m/s at 0.4 m/s surge, so the filtered crab source has something to follow). The laws
run 100 normal steps of 0.1 s; then one evaluation comes 600 s after the previous (a pause,
an outage, a stale period). Its change of every state and of psi_d must not exceed the
largest change of a normal step; then the normal steps go on as before the gap.
"""

import math

import numpy as np
import pytest

from vf_guidance.guidance import (guidance, GuidanceParams, initial_guidance_state,
                                  integration_step, LAW_NAMES)

STATE_FIELDS = ('y_int', 'beta_hat', 'u_f', 'v_f')
CASES = ([(law, 'measured') for law in LAW_NAMES]
         + [(law, 'filtered') for law in ('vector_field', 'los', 'nelson')])


def _evaluate(params, state, dt, y=3.0, u=0.4, v=0.05):
    return guidance(50.0, y, u, v, 0.0, 0.0, 0.0, state, params, dt)


def _change(a, b):
    out = {}
    for f in STATE_FIELDS:
        x, y = getattr(a, f), getattr(b, f)
        out[f] = 0.0 if (math.isnan(x) and math.isnan(y)) else abs(y - x)
    return out


@pytest.mark.parametrize('law, crab', CASES)
def test_a_600_s_pause_moves_no_state_more_than_a_normal_step(law, crab):
    p = GuidanceParams(guidance_law=law, crab_source=crab, crab_filter_tau=2.0)
    state = initial_guidance_state()
    # First from elsewhere (another offset and velocity), so that every state moves.
    out, state = _evaluate(p, state, 0.0, y=0.5, u=0.3, v=0.0)
    normal = {f: 0.0 for f in STATE_FIELDS}
    normal_psi = 0.0
    for k in range(100):
        new_out, new_state = _evaluate(p, state, 0.1)
        if k >= 50:      # the normal steps: the last 50 before the gap
            for f, c in _change(state, new_state).items():
                normal[f] = max(normal[f], c)
            normal_psi = max(normal_psi, abs(new_out.psi_d - out.psi_d))
        out, state = new_out, new_state
    gap_out, gap_state = _evaluate(p, state, 600.0)
    jump = _change(state, gap_state)
    print('%s/%s: largest normal step %s, psi_d %.3g rad; after 600 s %s, psi_d %.3g rad'
          % (law, crab, normal, normal_psi, jump, abs(gap_out.psi_d - out.psi_d)))
    for f in STATE_FIELDS:
        assert jump[f] <= normal[f], f
    assert abs(gap_out.psi_d - out.psi_d) <= normal_psi + 1e-15
    # The rule is exact: frozen over the gap, and the next normal step is as before.
    assert gap_state == state
    after_out, after_state = _evaluate(p, gap_state, 0.1)
    ref_out, ref_state = _evaluate(p, state, 0.1)
    assert after_state == ref_state and after_out.psi_d == ref_out.psi_d


def test_the_stateful_laws_do_move_in_a_normal_step():
    """Against a vacuous pass: ILOS, ALOS and the crab filter integrate at 0.1 s steps."""
    for law, crab, field in (('ilos', 'measured', 'y_int'), ('alos', 'measured', 'beta_hat'),
                             ('los', 'filtered', 'u_f')):
        p = GuidanceParams(guidance_law=law, crab_source=crab, crab_filter_tau=2.0)
        _, s0 = _evaluate(p, initial_guidance_state(), 0.0, y=0.5, u=0.3, v=0.0)
        _, s1 = _evaluate(p, s0, 0.1)
        assert getattr(s1, field) != getattr(s0, field), (law, field)


def test_ilos_step_by_hand_and_the_old_whole_gap_euler_step():
    """y_int' = D y_e / (D^2 + (y_e + kappa y_int)^2): one 0.1 s step by hand, 600 s frozen."""
    p = GuidanceParams(guidance_law='ilos')
    d, k, y_e = p.delta, p.ilos_kappa, 3.0
    _, s = _evaluate(p, initial_guidance_state(), 0.0)
    _, s1 = _evaluate(p, s, 0.1)
    assert s1.y_int == pytest.approx(0.1 * d * y_e / (d * d + y_e * y_e), abs=1e-15)
    _, s2 = _evaluate(p, s1, 600.0)
    assert s2.y_int == s1.y_int
    # One forward Euler step over the whole gap, as before the rule, moves it 6000x as far.
    whole = 600.0 * d * y_e / (d * d + (y_e + k * s1.y_int) ** 2)
    assert whole > 5000.0 * (s1.y_int - s.y_int)


@pytest.mark.parametrize('dt, expected', [(0.0, 0.0), (0.1, 0.1), (1.0, 1.0), (1.0001, 0.0),
                                          (600.0, 0.0), (-0.1, 0.0), (math.nan, 0.0),
                                          (math.inf, 0.0)])
def test_integration_step_is_dt_or_zero(dt, expected):
    assert integration_step(dt, 1.0) == expected


def test_the_fleet_arrays_follow_the_same_rule():
    """One code path: arrays of three ships, the states frozen across the gap elementwise."""
    p = GuidanceParams(guidance_law='ilos')
    st = initial_guidance_state(3)
    x, y = np.full(3, 50.0), np.array([1.0, 3.0, -2.0])
    u, v, z = np.full(3, 0.4), np.full(3, 0.05), np.zeros(3)
    for dt in (0.0, 0.1, 0.1):
        _, st = guidance(x, y, u, v, z, z, z, st, p, dt)
    _, gap = guidance(x, y, u, v, z, z, z, st, p, 600.0)
    np.testing.assert_array_equal(gap.y_int, st.y_int)
    one = initial_guidance_state()
    for dt in (0.0, 0.1, 0.1):
        _, one = guidance(50.0, 3.0, 0.4, 0.05, 0.0, 0.0, 0.0, one, p, dt)
    assert st.y_int[1] == pytest.approx(one.y_int, abs=1e-15)
