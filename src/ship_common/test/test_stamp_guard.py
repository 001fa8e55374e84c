"""Unit tests of the stamp guard (ship_common.stamp_guard): hand-derived steps and refusals."""

import math
import re

import pytest

from ship_common.stamp_guard import MAX_CLOCK_LEAD, StampGuard, step_since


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
    # The outlier is refused and never becomes the reference: 10.2 follows 10.1.
    assert [v.ok for v in verdicts] == [True, True, False, True, True]
    assert verdicts[3].dt == pytest.approx(0.1, abs=1e-9)
    assert verdicts[4].dt == pytest.approx(0.1, abs=1e-9)
    g.reset()
    assert g.check(500.0) == (0.0, '')


def test_guard_forgets_a_nan_stamp():
    g = StampGuard(0.5)
    g.check(1.0)
    assert not g.check(float('nan')).ok
    assert g.last == 1.0                  # the NaN did not become the reference
    assert g.check(7.0, now=7.0) == (0.0, '')   # a jump the clock vouches for


def test_equal_stamps_after_a_refused_one_are_refused_too():
    # The fault: /odom stamped 68 years ahead, 20 times; the first was refused, became the
    # reference, and the 19 equal ones after it passed with a step of 0.
    g = StampGuard(0.5)
    assert g.check(100.0, now=99.5).ok
    far = 100.0 + 68 * 365.25 * 86400
    verdicts = [g.check(far, now=99.6) for _ in range(20)]
    assert not any(v.ok for v in verdicts)
    assert all('jumped' in v.reason and 'does not vouch' in v.reason for v in verdicts)
    assert g.last == 100.0
    assert g.check(100.1, now=99.6).dt == pytest.approx(0.1, abs=1e-9)


def test_a_first_stamp_far_ahead_of_the_clock_is_refused_and_one_behind_is_taken():
    g = StampGuard(0.5)
    lead = MAX_CLOCK_LEAD
    check = g.check(50.0 + lead + 0.5, now=50.0)
    assert not check.ok and re.search(r'ahead of the node clock \(50 s\)', check.reason)
    assert g.last is None                                 # not a reference either
    assert g.check(50.0 + lead, now=50.0) == (0.0, '')    # the lead itself is taken
    g.reset()
    assert g.check(0.0, now=1.7e9) == (0.0, '')           # sim stamps on a wall-clock node


def test_data_leading_a_sparse_clock_is_followed_in_steps():
    # Lockstep: /clock every clock_publish_period (1 s) while the stamps advance 0.1 s a step.
    g = StampGuard(0.5)
    ok = [g.check(k * 0.1, now=float(int(k * 0.1))).ok for k in range(40)]
    assert all(ok)


@pytest.mark.parametrize('t, now, ok', [
    (0.0, 500.0, False),   # back to 0 before the restarted sim's /clock arrived: refused
    (0.0, 0.0, True),      # its /clock arrived (the sim republishes its first state): taken
    (0.0, 0.5, True),      # within max_step of the clock
    (0.0, 0.6, False),
    (520.0, 520.0, True),  # forward after an outage: the clock went on too
    (520.0, 519.4, False),
])
def test_a_jump_is_followed_only_where_the_clock_vouches_for_it(t, now, ok):
    g = StampGuard(0.5)
    assert g.check(500.0).ok
    check = g.check(t, now=now)
    assert check.ok == ok, check.reason
    assert g.last == (t if ok else 500.0)
