"""The envelope fit of the convergence tool, by hand and on one closed-loop case."""

import math

import numpy as np
import pytest

from ship_lab.convergence import (fit_case, largest_rate, nominal_rate, paper_rate,
                                  property_check, run_case, smallest_k)
from vf_guidance.guidance import GuidanceParams

P = GuidanceParams()
U = 0.41


def test_rates_of_a_pure_exponential():
    t = np.linspace(0.0, 100.0, 1001)
    e = 3.0 * np.exp(-0.05 * t)
    assert largest_rate(t, e, 3.0, 1.0) == pytest.approx(0.05)
    # k = 2: min over t of 0.05 + ln(2)/t, at the window's end.
    assert largest_rate(t, e, 3.0, 2.0) == pytest.approx(0.05 + math.log(2.0) / 100.0)
    assert smallest_k(t, e, 3.0, 0.05) == pytest.approx(1.0)
    assert smallest_k(t, e, 3.0, 0.06) == pytest.approx(math.exp(0.01 * 100.0))
    # A first move away (eq. 37 broken) leaves no rate with k = 1.
    assert largest_rate(t, e * (1.0 + 0.01 * (t < 5.0)), 3.0, 1.0) is None


def test_rates_of_the_theorem_by_hand():
    # LOS (theta = 1): Phi(y) = U / sqrt(D^2 + y^2), smallest at y = r; eq. 40 gives the same.
    r = 6.5
    assert nominal_rate('los', r, U, P) == pytest.approx(U / (6.5 * math.sqrt(2.0)), rel=1e-6)
    assert paper_rate(r, U, P, 'los') == pytest.approx(U / (6.5 * math.sqrt(2.0)))
    # Vector field, r = 1 m: C_r = exp(-0.4/e) = 0.8632 (min of |y|^(0.4|y|) at 1/e),
    # theta(1) = 1.4: c = 0.41 * 0.8632 / sqrt(6.5^2.8 + 1) = 0.02568 (grid: within 1e-3).
    c = U * math.exp(-0.4 / math.e) / math.sqrt(6.5 ** 2.8 + 1.0)
    assert paper_rate(1.0, U, P, 'vector_field') == pytest.approx(c, rel=1e-3)
    # r = 100 m: theta = 41, c ~ 0.41 * 0.863 / 100^41: a valid but vacuous rate.
    assert paper_rate(100.0, U, P, 'vector_field') < 1e-80
    assert paper_rate(5.0, U, P, 'ilos') is None
    assert 'C_r = 0.8632' in property_check('vector_field', P, 100.0)
    assert 'C_r = 0' in property_check('vector_field', GuidanceParams(theta_0=1.5), 100.0)
    assert 'does not apply' in property_check('alos', P, 100.0)


def test_vector_field_from_5_m():
    # Measured (docs/paper_claims.md): the ship first moves 0.09 % away (the turn's sway), so
    # eq. (37) and the k = 1 bound fail; with k = 2 the largest rate is 0.0432 1/s.
    c = fit_case('vector_field', run_case('vector_field', 5.0))
    assert c.e0 == pytest.approx(5.0)
    assert 1.0 < c.max_ratio < 1.002
    assert c.lam[1] is None
    assert c.lam[2] == pytest.approx(0.0432, rel=0.1)
    assert c.t_w == pytest.approx(122.9, rel=0.1)
