"""The op namespaces (floats and arrays agree) and the one RK4 step."""

import math

import numpy as np
import pytest

from ship_common.angles import wrap_to_pi
from ship_common.integrate import rk4_step, sequence_rk4
from ship_common.xp import ARRAY, ops, SCALAR


def test_ops_picks_by_type():
    assert ops(1.0) is SCALAR
    assert ops(np.zeros(3)) is ARRAY


@pytest.mark.parametrize('a', [math.pi, -math.pi, 3 * math.pi, -3 * math.pi, 4 * math.pi, 0.0,
                               -1e-17, 7.5, -7.5])
def test_array_wrap_matches_scalar(a):
    got = ARRAY.wrap_to_pi(np.array([a]))[0]
    assert got == wrap_to_pi(a)
    assert -math.pi <= got < math.pi


def test_where_clip_agree():
    x = np.array([-2.0, 0.5, 3.0])
    assert ARRAY.clip(x, -1.0, 1.0).tolist() == [SCALAR.clip(v, -1.0, 1.0) for v in x]
    assert ARRAY.where(x > 0, x, -x).tolist() == [SCALAR.where(v > 0, v, -v) for v in x]


def test_rk4_one_step_is_the_fourth_order_taylor_polynomial():
    # y' = -y: one RK4 step of h gives 1 - h + h^2/2 - h^3/6 + h^4/24 exactly.
    h = 0.3
    (y,) = rk4_step(lambda s: (-s[0],), (1.0,), h)
    assert y == pytest.approx(1 - h + h ** 2 / 2 - h ** 3 / 6 + h ** 4 / 24, abs=1e-15)


def test_rk4_on_arrays_equals_per_element():
    def f(s):
        x, v = s
        return v, -ops(x).sin(x)
    x0 = np.array([0.1, 1.0, 2.5])
    v0 = np.array([0.0, -0.3, 0.2])
    xa, va = rk4_step(f, (x0, v0), 0.1)
    for i in range(3):
        xs, vs = rk4_step(f, (float(x0[i]), float(v0[i])), 0.1)
        assert xa[i] == pytest.approx(xs, abs=1e-15)
        assert va[i] == pytest.approx(vs, abs=1e-15)


def test_rk4_on_one_state_array_equals_the_tuple_of_components():
    def f(s):
        x, v = s
        return ops(x).stack((v, -ops(x).sin(x)))
    y = np.array([[0.1, 1.0, 2.5], [0.0, -0.3, 0.2]])
    got = rk4_step(f, y, 0.1)
    want = rk4_step(lambda s: (s[1], -np.sin(s[0])), (y[0], y[1]), 0.1)
    assert np.array_equal(got[0], want[0]) and np.array_equal(got[1], want[1])


@pytest.mark.parametrize('n', [1, 3, 7])
def test_written_out_sequence_form_equals_the_array_form_bit_for_bit(n):
    # The sequence form is generated per component count (integrate.sequence_rk4); its sums
    # must be those of the array form, in the same order, to the last bit.
    def f(s):
        xp = ops(s[0])
        return tuple(xp.sin(s[(i + 1) % n]) - 0.3 * s[i] * s[i] for i in range(n))
    rng = np.random.default_rng(7)
    step = sequence_rk4(n)
    for _ in range(200):
        y0 = [float(v) for v in rng.uniform(-3.0, 3.0, n)]
        h = float(rng.uniform(0.01, 0.5))
        want = rk4_step(lambda s: np.array(f(tuple(s))), np.array(y0), h)
        got = step(f, tuple(y0), h)
        assert isinstance(got, list) and len(got) == n
        assert got == want.tolist()
        assert rk4_step(f, tuple(y0), h) == got


@pytest.mark.parametrize('a', [math.pi, -math.pi, 3 * math.pi, -1e-17, -0.0, 0.0, 7.5,
                               math.nan])
def test_float_wrap_branch_equals_the_array_branch(a):
    got = wrap_to_pi(a)
    want = float(wrap_to_pi(np.array([a]))[0])
    assert type(got) is float
    assert (math.isnan(got) and math.isnan(want)) or (got == want and math.copysign(
        1.0, got) == math.copysign(1.0, want))
