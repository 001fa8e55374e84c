"""Sim time in integer nanoseconds and stamps: hand-derived values, negative times, rounding."""

import math

import pytest

from ship_common.timeutil import NS_PER_S, seconds_to_ns, split_ns, to_ns, to_seconds


@pytest.mark.parametrize('seconds, ns', [
    (0.0, 0),
    (1.5, 1_500_000_000),
    (0.1, 100_000_000),               # 0.1 * 1e9 = 100000000.00000001: rounds, not truncates
    (1e6, 1_000_000_000_000_000),     # mission.time_limit's largest value
    (1.0000000004, 1_000_000_000),    # 0.4 ns rounds down
    (1.0000000006, 1_000_000_001),    # 0.6 ns rounds up
    (-0.25, -250_000_000),
    (-1.0000000006, -1_000_000_001),  # to the nearest, not toward zero (int() would give -1e9)
    (-1.0000000004, -1_000_000_000),
])
def test_seconds_round_to_the_nearest_nanosecond(seconds, ns):
    assert seconds_to_ns(seconds) == ns
    assert type(seconds_to_ns(seconds)) is int


def test_a_non_finite_time_is_refused_not_turned_into_a_number():
    with pytest.raises(ValueError):
        seconds_to_ns(math.nan)
    with pytest.raises(OverflowError):
        seconds_to_ns(math.inf)


@pytest.mark.parametrize('ns, stamp', [
    (0, (0, 0)),
    (999_999_999, (0, 999_999_999)),
    (1_000_000_000, (1, 0)),
    (1_500_000_000, (1, 500_000_000)),
    (586_500_000_000, (586, 500_000_000)),
    # Before 0 (rclpy's Time refuses it; a stamp difference may be): sec rounds down and
    # nanosec stays in [0, 1e9), the field's range: -1 ns is sec -1 + 999999999 ns.
    (-1, (-1, 999_999_999)),
    (-1_500_000_000, (-2, 500_000_000)),
    (-1_000_000_000, (-1, 0)),
])
def test_split_and_join_nanoseconds(ns, stamp):
    assert split_ns(ns) == stamp
    assert 0 <= stamp[1] < NS_PER_S
    assert to_ns(*stamp) == ns


@pytest.mark.parametrize('stamp, seconds', [
    ((0, 0), 0.0),
    ((1, 500_000_000), 1.5),
    ((-2, 500_000_000), -1.5),
    ((-1, 999_999_999), -1e-9),
    ((586, 500_000_000), 586.5),
])
def test_stamp_to_seconds(stamp, seconds):
    assert to_seconds(*stamp) == pytest.approx(seconds, abs=1e-15)


def test_the_one_formula_of_sim_time():
    # t = sec + nanosec * 1e-9: 3e8 * 1e-9 is 0.30000000000000004, not 0.3, and every node,
    # the bag reader and the in-process runner must get that same float; with a whole second
    # added, 1 + 0.30000000000000004 rounds to the float 1.3.
    assert to_seconds(0, 300_000_000) == 0.30000000000000004
    assert to_seconds(1, 300_000_000) == 1.3
    assert to_seconds(586, 500_000_000) == 586.5


@pytest.mark.parametrize('ns', [1, 100_000_000, 123_456_789_012, 10 ** 15 + 1,
                                -1, -123_456_789_012])
def test_nanoseconds_survive_the_round_trip_through_seconds(ns):
    # To 1e6 s (the largest time limit) and 1 ns beyond, a float second keeps the nanosecond:
    # its spacing there is 1.2e-10 s.
    assert seconds_to_ns(to_seconds(*split_ns(ns))) == ns
