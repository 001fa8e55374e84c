"""Unit tests of the stamp guard (ship_common.stamp_guard): hand-derived steps and refusals."""

import math
import re

import pytest

from ship_common.stamp_guard import StampGuard, step_since


def test_first_stamp_and_equal_stamps_give_a_zero_step():
    assert step_since(None, 12.3, 0.5) == (0.0, '')
    assert step_since(12.3, 12.3, 0.5) == (0.0, '')   # lockstep republishes its first state


def test_a_step_up_to_max_step_is_accepted():
    check = step_since(10.0, 10.1, 0.5)
    assert check.ok and check.dt == pytest.approx(0.1, abs=1e-12)
    assert step_since(10.0, 10.5, 0.5).ok                # the limit itself is accepted


@pytest.mark.parametrize('t, match', [
    (2e9, r'jumped 2e\+09 s ahead .*max_step = 0.5 s'),  # the /odom that froze the autopilot
    (10.6, r'jumped 0.6 s ahead'),
    (9.9, r'went backwards by 0.1 s'),
    (float('nan'), r'not finite'),
    (math.inf, r'not finite'),
])
def test_jumps_backward_steps_and_nan_are_refused_with_a_reason(t, match):
    check = step_since(10.0, t, 0.5)
    assert not check.ok and check.dt == 0.0
    assert re.search(match, check.reason), check.reason


def test_guard_follows_a_clock_that_really_jumped_and_survives_an_outlier():
    g = StampGuard(0.5)
    verdicts = [g.check(t) for t in (10.0, 10.1, 2e9, 10.2, 10.3)]
    assert [v.ok for v in verdicts] == [True, True, False, False, True]
    assert verdicts[4].dt == pytest.approx(0.1, abs=1e-9)
    g.reset()
    assert g.check(500.0) == (0.0, '')


def test_guard_forgets_a_nan_stamp():
    g = StampGuard(0.5)
    g.check(1.0)
    assert not g.check(float('nan')).ok
    assert g.check(7.0) == (0.0, '')      # no previous stamp left to compare with
