"""Unit tests of the baseline laws, crab-angle sources and law states, with hand-derived values."""

import math
import re

import numpy as np
import pytest

from ship_common.params import ParameterError
from vf_guidance.guidance import (CRAB_SOURCES, guidance, GuidanceParams, GuidanceState,
                                  initial_guidance_state, LAW_NAMES, LAWS, law_alos, law_ilos,
                                  LawInputs)

D = 6.5  # Delta [m]


def _law(name, **kw):
    return GuidanceParams(guidance_law=name, **kw)


def _first(params, y, u=0.4, v=0.0, gamma_p=0.0, x=0.0):
    """First evaluation (fresh state, dt = 0) for a ship at (x, y), path through (0, 0)."""
    return guidance(x, y, u, v, 0.0, 0.0, gamma_p, initial_guidance_state(), params, 0.0)


def test_every_law_is_registered_and_the_default_is_the_papers():
    assert tuple(LAWS) == LAW_NAMES
    assert GuidanceParams().guidance_law == 'vector_field'
    assert GuidanceParams().crab_source == 'measured'
    assert 'eq. (13)' in LAWS['vector_field'].__doc__
    for name in LAW_NAMES[1:]:
        assert re.search(r'\b(19|20)\d\d\b', LAWS[name].__doc__)   # the source, with its year


# Northbound path (gamma_p = 0): y_e = east offset. psi_d = chi_d - beta.
@pytest.mark.parametrize('name, y, chi_d', [
    ('los', 6.5, -math.pi / 4),                   # atan(6.5/6.5) = 45 deg to port
    ('los', -3.25, math.atan(0.5)),               # 0.463648 rad to starboard
    ('nelson', 6.5, -0.655196),                   # (pi/3)(2/pi) atan(3/13 * 6.5) = 2/3 atan(1.5)
    ('nelson', -3.25, 0.429001),                  # 2/3 atan(0.75)
    ('ilos', 6.5, -math.pi / 4),                  # LOS course; y_int = 0 on the first call
    ('alos', -6.5, math.pi / 4),
    ('vector_field', 6.5, -math.pi / 4),          # (6.5/6.5)^3.6 = 1
])
def test_course_by_hand_both_signs(name, y, chi_d):
    out, _ = _first(_law(name), y)
    assert out.y_e == pytest.approx(y)
    assert out.chi_d == pytest.approx(chi_d, abs=1e-6)


def test_laws_with_crab_source_subtract_the_measured_crab_angle():
    beta = math.atan2(0.1, 0.4)   # 0.244979 rad
    for name in ('vector_field', 'los', 'nelson'):
        out, _ = _first(_law(name), 6.5, v=0.1)
        assert out.beta == pytest.approx(beta)
        assert out.psi_d == pytest.approx(out.chi_d - beta)
        off, _ = _first(_law(name, crab_source='none'), 6.5, v=0.1)
        assert off.beta == 0.0 and off.psi_d == pytest.approx(off.chi_d)
    for name in ('ilos', 'alos'):     # their own compensation; the measured one is not used
        out, _ = _first(_law(name), 6.5, v=0.1)
        assert out.beta == 0.0


def test_filtered_crab_angle_is_a_first_order_low_pass():
    p = _law('los', crab_source='filtered', crab_filter_tau=10.0, max_integration_step=10.0)
    out, st = _first(p, 0.0, v=0.1)
    assert out.beta == pytest.approx(math.atan2(0.1, 0.4))   # started at the first sample
    # After dt = tau with v = 0: v_f = 0.1 e^-1 = 0.036788, beta = atan2(v_f, 0.4) = 0.091712
    out, st = guidance(0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.0, st, p, 10.0)
    assert st.v_f == pytest.approx(0.1 * math.exp(-1.0))
    assert out.beta == pytest.approx(0.091712, abs=1e-6)


def test_ilos_integrates_and_its_denominator_winds_down():
    p = _law('ilos')   # kappa = 0.1 m/s
    _, st = _first(p, 6.5)
    assert st.y_int == 0.0
    # y_int' = D y_e / (D^2 + (y_e + kappa y_int)^2) = 6.5 * 6.5 / (42.25 + 42.25) = 0.5 s/s
    out, st = guidance(0.0, 6.5, 0.4, 0.0, 0.0, 0.0, 0.0, st, p, 1.0)
    assert st.y_int == pytest.approx(0.5)
    # psi_d = -atan((6.5 + 0.1 * 0.5) / 6.5) = -0.789230
    assert out.psi_d == pytest.approx(-0.789230, abs=1e-6)
    assert out.beta == pytest.approx(0.003831, abs=1e-6)
    # Anti-windup of the source: at y_e = 1000 m the rate is D/y_e = 0.0065, not y_e/D = 154.
    res = law_ilos(LawInputs(1000.0, 0.0, 0.0, GuidanceState(), p, 1.0))
    assert res.state.y_int == pytest.approx(6.5 * 1000.0 / (42.25 + 1e6), rel=1e-12)
    assert res.state.y_int < 0.0066
    # Negative side: the integral goes the other way.
    res = law_ilos(LawInputs(-6.5, 0.0, 0.0, GuidanceState(), p, 1.0))
    assert res.state.y_int == pytest.approx(-0.5)


def test_alos_adapts_and_is_projected():
    p = _law('alos')   # gamma = 0.0024 1/(m s)
    _, st = _first(p, 6.5)
    # beta_hat' = gamma D y_e / sqrt(D^2 + y_e^2) = 0.0024 * 42.25 / 9.19239 = 0.0110309
    out, st = guidance(0.0, 6.5, 0.4, 0.0, 0.0, 0.0, 0.0, st, p, 1.0)
    assert st.beta_hat == pytest.approx(0.0110309, abs=1e-7)
    assert out.psi_d == pytest.approx(-math.pi / 4 - 0.0110309, abs=1e-7)
    # Projection onto [-1.2, 1.2] rad (anti-windup), both sides.
    assert law_alos(LawInputs(100.0, 0.0, 0.0, GuidanceState(beta_hat=1.19), p,
                              10.0)).beta == 1.2
    assert law_alos(LawInputs(-100.0, 0.0, 0.0, GuidanceState(beta_hat=-1.19), p,
                              10.0)).beta == -1.2


@pytest.mark.parametrize('name', ['ilos', 'alos'])
def test_states_restart_on_a_leg_switch(name):
    p = _law(name)
    st = GuidanceState(y_int=0.7, beta_hat=0.2, gamma_prev=0.0)
    # gamma_p jumps by 0.3 rad (> leg_switch_angle 0.05): a new leg, states from 0 (dt = 0).
    _, new = guidance(0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.3, st, p, 0.0)
    assert (new.y_int, new.beta_hat, new.gamma_prev) == (0.0, 0.0, 0.3)
    # A slow turn (0.01 rad between two calls, a spline) keeps them.
    _, new = guidance(0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.01, st, p, 0.0)
    assert (new.y_int, new.beta_hat) == (0.7, 0.2)
    # Across +-pi the jump is measured wrapped: 179 deg -> -179 deg is 2 deg, kept.
    st2 = st._replace(gamma_prev=math.radians(179.0))
    _, new = guidance(0.0, 0.0, 0.4, 0.0, 0.0, 0.0, math.radians(-179.0), st2, p, 0.0)
    assert (new.y_int, new.beta_hat) == (0.7, 0.2)
    _, new = guidance(0.0, 0.0, 0.4, 0.0, 0.0, 0.0, 0.3, st,
                      _law(name, reset_on_leg_switch=False), 0.0)
    assert (new.y_int, new.beta_hat) == (0.7, 0.2)


@pytest.mark.parametrize('name, chi_deg', [
    ('los', -136.004364),            # 179 + atan(6.49901/6.5) = 223.9956 deg, wrapped
    ('nelson', -143.462730),         # 179 + 2/3 atan(3/13 * 6.49901) deg, wrapped
    ('vector_field', -136.015707),   # 179 + atan(0.999848^3.599604) = 223.984293 deg
])
def test_course_wraps_at_pi(name, chi_deg):
    # Path heading 179 deg; the ship 6.5 m east of it is to port: y_e = 6.5 cos(179 deg).
    out, _ = _first(_law(name), 6.5, gamma_p=math.radians(179.0))
    assert out.y_e == pytest.approx(-6.499010, abs=1e-6)
    assert math.degrees(out.chi_d) == pytest.approx(chi_deg, abs=1e-3)
    assert -math.pi <= out.chi_d < math.pi and -math.pi <= out.psi_d < math.pi


@pytest.mark.parametrize('name', LAW_NAMES)
@pytest.mark.parametrize('crab', CRAB_SOURCES)
def test_arrays_give_the_scalar_results(name, crab):
    rng = np.random.default_rng(7)
    n = 16
    x, y = rng.uniform(-50, 50, n), rng.uniform(-50, 50, n)
    u, v = rng.uniform(0.0, 0.5, n), rng.uniform(-0.2, 0.2, n)
    gam = rng.uniform(-math.pi, math.pi, n)
    p = _law(name, crab_source=crab)
    st_a = initial_guidance_state(n)
    st_s = [GuidanceState() for _ in range(n)]
    for k, dt in enumerate((0.0, 0.1, 0.1)):
        g = gam + (0.3 if k == 2 else 0.0)          # a leg switch at the third step
        out_a, st_a = guidance(x, y, u, v, 0.0 * x, 0.0 * x, g, st_a, p, dt)
        for i in range(n):
            out_s, st_s[i] = guidance(float(x[i]), float(y[i]), float(u[i]), float(v[i]), 0.0,
                                      0.0, float(g[i]), st_s[i], p, dt)
            for f in ('y_e', 'chi_d', 'beta', 'psi_d'):
                assert getattr(out_a, f)[i] == pytest.approx(getattr(out_s, f), abs=1e-12)
            assert isinstance(out_s.psi_d, float)
        x, y = x + 0.05, y - 0.03


@pytest.mark.parametrize('field, value', [('guidance_law', 'pid'), ('crab_source', 'gps'),
                                          ('ilos_kappa', 0.0), ('alos_gamma', float('nan')),
                                          ('nelson_chi_inf', 2.0), ('crab_filter_tau', -1.0),
                                          ('leg_switch_angle', float('inf'))])
def test_bad_law_parameters_are_refused(field, value):
    with pytest.raises(ParameterError, match=field):
        GuidanceParams(**{field: value})
