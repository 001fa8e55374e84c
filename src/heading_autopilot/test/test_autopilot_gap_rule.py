"""
No jump after a gap: the autopilot's reference filter and SMC integral across a 600 s pause.

The ship turns towards a heading reference 0.03 rad off (filter and integral both moving);
after 200 normal steps of 0.1 s one step comes 600 s after the previous. Its change of the
filter state, of z and of the rudder command must not exceed the largest normal step's.
"""

import math

import pytest

from heading_autopilot.smc import autopilot_step, AutopilotParams, AutopilotState

P = AutopilotParams()


def _fields(st):
    return {'psi_d': st.ref.psi, 'r_d': st.ref.r, 'a_d': st.ref.a, 'z': st.z}


def test_a_600_s_pause_moves_nothing_more_than_a_normal_step():
    st = AutopilotState()
    psi, r = 0.0, 0.002
    out, st = autopilot_step(st, psi, r, 0.03, 0.0, P)
    normal = {k: 0.0 for k in ('psi_d', 'r_d', 'a_d', 'z', 'delta_c')}
    for k in range(200):
        new_out, new_st = autopilot_step(st, psi, r, 0.03, 0.1, P)
        if k >= 100:
            a, b = _fields(st), _fields(new_st)
            for f in a:
                normal[f] = max(normal[f], abs(b[f] - a[f]))
            normal['delta_c'] = max(normal['delta_c'], abs(new_out.delta_c - out.delta_c))
        out, st = new_out, new_st
    gap_out, gap_st = autopilot_step(st, psi, r, 0.03, 600.0, P)
    a, b = _fields(st), _fields(gap_st)
    jump = {f: abs(b[f] - a[f]) for f in a}
    jump['delta_c'] = abs(gap_out.delta_c - out.delta_c)
    print('largest normal step %s; after 600 s %s' % (normal, jump))
    for f in jump:
        assert jump[f] <= normal[f] + 1e-15, f
    assert normal['z'] > 0.0 and normal['psi_d'] > 0.0       # both were moving
    # Frozen exactly; the next normal step is the one the gap interrupted.
    assert gap_st == st
    nxt, nst = autopilot_step(gap_st, psi, r, 0.03, 0.1, P)
    ref, rst = autopilot_step(st, psi, r, 0.03, 0.1, P)
    assert nst == rst and nxt.delta_c == ref.delta_c


def test_before_the_rule_the_integral_took_the_whole_gap_at_once():
    """Hand value: 600 s of psi~ = -0.1 rad is z = -60 rad s, past the clamp of 30 rad s."""
    p = AutopilotParams(max_integration_step=3600.0)     # no gap: the old behaviour
    st = AutopilotState()
    out, st = autopilot_step(st, 0.0, 0.0, 0.1, 0.0, p)
    out, st2 = autopilot_step(st, 0.0, 0.0, 0.1, 600.0, p)
    assert st2.z == pytest.approx(-p.integral_limit) or out.saturated
    _, frozen = autopilot_step(st, 0.0, 0.0, 0.1, 600.0, P)
    assert frozen.z == st.z == 0.0


@pytest.mark.parametrize('dt', [math.nan, math.inf])
def test_a_non_finite_step_is_still_refused(dt):
    with pytest.raises(ValueError, match='not finite'):
        autopilot_step(AutopilotState(), 0.0, 0.0, 0.1, dt, P)
