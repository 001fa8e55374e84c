"""
A bag that lacks answers says so and is not trusted past the gap (issue 15).

An in-process run of short_two_legs written as the recorder writes it, without /heading_ref
at states 20-29 and with the recorder's report of it: analyze_bag warns with the topic, the
count and the times, the metrics leave those states out, and --replay stops at t = 2.0 s.
"""

import json
import math

import pytest
from rclpy.serialization import serialize_message

from ship_bags.bag_recorder import scenario_record
from ship_lab.replay import load_series, replay_guidance
from ship_bags.bag_writer import BagWriter, qos_dict
from ship_common.timeutil import seconds_to_ns
from ship_lab import analyze_bag
from ship_lab.series_to_bag import series_messages, TOPIC_TYPES
from ship_mission.closed_loop import run_batch
from ship_mission.scenario_values import scenario_values
from ship_mission.suite_config import load_config

GAP = range(20, 30)


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    cfg = load_config('short_two_legs')
    ts = run_batch(cfg)
    folder = str(tmp_path_factory.mktemp('inexact') / 'bag')
    record, custom = scenario_record(cfg.path, scenario_values(cfg.path))
    custom['placement'] = 'inexact'
    custom['placement_report'] = json.dumps({
        'lost': {'/heading_ref': len(GAP)}, 'uncertain': {}, 'holes_ns': [],
        'recovered_from_clock': 0, 'lost_before_first': {}, 'extra': {},
        'missing': {'/heading_ref': {'count': len(GAP), 'first_ns': GAP[0] * 100_000_000,
                                     'last_ns': GAP[-1] * 100_000_000}}})
    w = BagWriter(folder, custom, record)
    for topic, ty in TOPIC_TYPES.items():
        w.add_topic(topic, ty, [qos_dict('reliable', 'volatile')])
    for i, topic, m in series_messages(ts, cfg):
        if topic == '/heading_ref' and i in GAP:
            continue
        w.write(topic, seconds_to_ns(float(ts.data['t'][max(i, 0)])), serialize_message(m))
    w.close()
    return folder, ts


def test_analyze_bag_names_the_gap_and_replay_stops_there(bag, capsys):
    folder, _ = bag
    assert analyze_bag.main([folder, '--replay']) == 0
    out = capsys.readouterr().out
    assert ('WARNING: the bag lacks /heading_ref at 10 states between t = 2.0 and 2.9 s; '
            'those samples are left out of the metrics') in out
    assert 'replay stopped at t = 2.0 s' in out


def test_the_gap_is_left_out_and_the_replay_compares_only_before_it(bag):
    folder, ts = bag
    bs = load_series(folder)
    psi_d = bs.series.data['psi_d']
    assert all(math.isnan(psi_d[k]) for k in GAP)
    assert not any(math.isnan(psi_d[k]) for k in range(GAP[0]))
    r = replay_guidance(bs)
    assert r['stopped_at_s'] == pytest.approx(2.0)
    assert r['samples_compared'] == GAP[0]
    assert r['heading_ref_max_abs_diff_rad'] < 1e-12
