"""Unit tests of ship_common.inputs: data clock, staleness, input watchdog, pairing."""

import math

from ship_common.inputs import DataClock, FreshPair, InputWatchdog, is_stale, StampPairer


def test_is_stale_counts_the_timeout_itself_as_fresh_and_nan_or_never_as_stale():
    assert not is_stale(10.0, 11.0, 1.0)          # exactly the timeout: fresh
    assert is_stale(10.0, 11.000001, 1.0)
    assert not is_stale(10.0, 9.0, 1.0)           # a clock behind the stamp: fresh
    assert is_stale(None, 0.0, 1.0)
    assert is_stale(math.nan, 5.0, 1.0)
    assert is_stale(10.0, math.nan, 1.0)


def test_data_clock_is_the_later_of_the_node_clock_and_the_newest_stamp():
    c = DataClock()
    assert c.now(3.0) == 3.0                      # no stamp yet: the node clock
    c.saw(12.5)
    assert c.now(10.0) == 12.5                    # sparse /clock lags: the data lead
    assert c.now(20.0) == 20.0                    # wall clock, dead sensor: the clock leads
    c.saw(0.1)                                    # a restarted sim: follow the new stamps
    assert c.now(0.0) == 0.1


def test_watchdog_reports_stale_inputs_in_declared_order():
    w = InputWatchdog(('odometry', 'heading reference'))
    assert w.stale(100.0, 1.0) == []              # nothing yet: nothing is stale
    w.fed('odometry', 10.0)
    # The heading never came: counted from the first input (10 s), so 0.5 s later it is fresh.
    assert w.stale(10.5, 1.0) == []
    w.fed('odometry', 11.4)
    assert w.stale(11.5, 1.0) == ['heading reference']
    w.fed('heading reference', 11.5)
    w.fed('odometry', 11.6)
    assert w.stale(12.5, 1.0) == []
    assert w.stale(12.55, 1.0) == ['heading reference']
    assert w.stale(13.0, 1.0) == ['odometry', 'heading reference']
    assert w.stale(13.0, 2.0) == []               # the timeout is read at each check


def test_stamp_pairer_pairs_equal_stamps_in_either_order_and_bounds_what_it_keeps():
    p: StampPairer[str, str] = StampPairer(keep=3)
    assert p.add_a(1, 'odom1') is None
    assert p.add_b(1, 'ref1') == 'odom1'          # odometry first
    assert p.add_b(2, 'ref2') is None
    assert p.add_a(2, 'odom2') == 'ref2'          # reference first
    assert (len(p.a), len(p.b)) == (0, 0)         # both forgotten once paired
    for k in range(10, 15):                       # references whose odometry never comes
        assert p.add_b(k, 'ref%d' % k) is None
    assert list(p.b) == [12, 13, 14]              # the oldest are dropped
    assert p.add_a(10, 'odom10') is None          # its reference was dropped: waits
    assert p.add_a(13, 'odom13') == 'ref13'


def test_fresh_pair_fires_once_per_new_message_of_each():
    f: FreshPair[str, float] = FreshPair()
    assert f.put_a('s0') is None
    assert f.put_b(1.0) == ('s0', 1.0)
    assert f.put_b(2.0) is None                   # the state was used: wait for a new one
    assert f.put_a('s1') == ('s1', 2.0)
    assert f.put_a('s2') is None
    assert f.put_a('s3') is None                  # a newer state replaces the waiting one
    f.clear()                                     # a safe output: both used
    assert f.put_b(3.0) is None
    assert f.put_a('s4') == ('s4', 3.0)
