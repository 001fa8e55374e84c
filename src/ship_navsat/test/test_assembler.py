"""ship_navsat.assembler: which heading and velocity go with a fix."""

import pytest

from ship_navsat.assembler import Assembler, FIX, HEADING, VELOCITY


def test_exact_pairs_the_three_of_one_stamp_in_any_order():
    a = Assembler('exact')
    assert a.add(FIX, 200, 'f2') is None
    assert a.add(HEADING, 100, 'h1') is None
    assert a.add(VELOCITY, 200, 'v2') is None
    assert a.add(HEADING, 200, 'h2') == (200, 'f2', 'h2', 'v2')
    assert a.add(VELOCITY, 100, 'v1') is None
    assert a.add(FIX, 100, 'f1') == (100, 'f1', 'h1', 'v1')
    assert not a.slots


def test_exact_forgets_the_oldest_incomplete_stamps():
    a = Assembler('exact', keep=2)
    for t in (1, 2, 3):
        a.add(FIX, t, t)
    assert list(a.slots) == [2, 3]


def test_latest_takes_the_newest_within_max_age_or_says_why():
    a = Assembler('latest', max_age_ns=500)
    assert a.add(FIX, 1000, 'f') is None and a.why == 'no heading yet'
    a.add(HEADING, 900, 'h')
    a.add(VELOCITY, 400, 'v')
    assert a.add(FIX, 1000, 'f') is None and a.why.startswith('velocity') and 'older' in a.why
    a.add(VELOCITY, 1000, 'v2')
    assert a.add(FIX, 1000, 'f') == (1000, 'f', 'h', 'v2') and a.why == ''
    a.add(HEADING, 1100, 'h3')
    assert a.add(FIX, 1050, 'f') is None and 'after the fix' in a.why


def test_unknown_pairing_or_part_is_refused():
    with pytest.raises(ValueError):
        Assembler('nearest')
    with pytest.raises(ValueError):
        Assembler().add('odom', 0, None)
