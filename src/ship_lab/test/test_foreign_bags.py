"""
Bags of another rosbag2 writer (rosbags), shaped as ``ros2 bag record -s mcap`` writes them.

One in-process run of paper_straight (two steps added past completion, as the sim makes them
before its halt arrives) becomes the suite's messages; our writer records it as the recorder
does (sim-time log times, the scenario stored), rosbags' writer as a vessel's recorder would
(wall-clock log times, no scenario record, an extra topic, no /clock, /path_reference or
/diagnostics). The metrics of both must agree.
"""

import json

import numpy as np
import pytest
from rclpy.serialization import serialize_message
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

from ship_bags import play_bag

from ship_bags.bag_format import MCAP_MAGIC
from ship_bags.bag_reader import ROSBAGS
from ship_bags.bag_recorder import scenario_record
from ship_lab.replay import load_series, replay_guidance
from ship_bags.bag_writer import BagWriter, qos_dict
from ship_common.timeutil import seconds_to_ns
from ship_lab import analyze_bag
from ship_lab.series_to_bag import series_messages, TOPIC_TYPES
from ship_mission.closed_loop import run_batch
from ship_mission.metrics import compute_metrics, mark_missing
from ship_mission.scenario_values import scenario_values
from ship_mission.suite_config import load_config
from ship_mission.time_series import TimeSeries

KEY_METRICS = ('time_to_complete_s', 'cte_rms_after_approach_m', 'cte_max_after_approach_m',
               'cte_rms_m', 'heading_error_rms_deg', 'rudder_mean_abs_deg',
               'rudder_rate_mean_abs_deg_s', 'rudder_saturated_share')
LATCHED = ('/path', '/mission_complete')
WALL0_NS = 1_765_432_100_123_456_789      # a wall-clock start, 2025
WALL_STEP_NS = 37_000_000                 # one 0.1 s control step every 37 ms of wall time
FOREIGN_DROPS = {'/clock', '/path_reference'}


def _qos(latched):
    t0 = QosTime(0, 0)
    return Qos(QosHistory.KEEP_LAST, 1 if latched else 10, QosReliability.RELIABLE,
               QosDurability.TRANSIENT_LOCAL if latched else QosDurability.VOLATILE, t0, t0,
               QosLiveliness.AUTOMATIC, t0, False)


@pytest.fixture(scope='module')
def run(tmp_path_factory):
    cfg = load_config('paper_straight')
    ts = run_batch(cfg)
    assert ts.complete
    d = {k: np.concatenate([v, [v[-1], v[-1]]]) for k, v in ts.data.items()}
    d['t'][-2:] = ts.data['t'][-1] + np.array([0.1, 0.2])
    d['x'][-2:] = ts.data['x'][-1] + np.array([0.08, 0.16])
    longer = TimeSeries(d, True, float(d['t'][-1]))
    msgs = [(i, topic, serialize_message(m)) for i, topic, m in series_messages(longer, cfg)]
    base = tmp_path_factory.mktemp('foreign')
    ours = str(base / 'ours')
    record, custom = scenario_record(cfg.path, scenario_values(cfg.path))
    w = BagWriter(ours, custom, record)
    for topic, ty in TOPIC_TYPES.items():
        w.add_topic(topic, ty, [qos_dict('reliable', 'transient_local' if topic in LATCHED
                                         else 'volatile')])
    for i, topic, data in msgs:
        w.write(topic, seconds_to_ns(float(d['t'][max(i, 0)])), data)
    w.close()
    ours_bs, ours_m = metrics_of(ours)
    return {'cfg': cfg, 'ts': ts, 'msgs': msgs, 'ours': ours, 'base': base,
            'ours_len': len(ours_bs.series), 'ours_m': ours_m}


def write_foreign(run, name, drop=(), keep=(), storage=StoragePlugin.MCAP, corrupt=None):
    """Write the run with rosbags' writer as `ros2 bag record` would; return the folder."""
    folder = run['base'] / name
    store = get_typestore(Stores.ROS2_JAZZY)
    Log = store.types['rcl_interfaces/msg/Log']
    Time = store.types['builtin_interfaces/msg/Time']
    skip = (FOREIGN_DROPS - set(keep)) | set(drop)
    with Writer(folder, version=9, storage_plugin=storage) as w:
        conns = {}
        for topic, ty in TOPIC_TYPES.items():
            if topic not in skip:
                conns[topic] = w.add_connection(topic, ty, typestore=store,
                                                offered_qos_profiles=[_qos(topic in LATCHED)])
        rosout = w.add_connection('/rosout', 'rcl_interfaces/msg/Log', typestore=store,
                                  offered_qos_profiles=[_qos(False)])
        order = {}
        for i, topic, data in run['msgs']:
            if topic in skip:
                continue
            # Arrival after the state answered, in the nodes' publishing order.
            k = order[i] = order.get(i, 0) + 1
            stamp = WALL0_NS + (i + 1) * WALL_STEP_NS + k * 150_000
            if corrupt and topic == corrupt[0] and i == corrupt[1]:
                data = data[:len(data) // 3]
            w.write(conns[topic], stamp, data)
            if i % 500 == 0 and topic == '/odom':
                log = Log(stamp=Time(sec=stamp // 10 ** 9, nanosec=stamp % 10 ** 9), level=20,
                          name='ship_sim', msg='step %d' % i, file='node.py',
                          function='step', line=1)
                w.write(rosout, stamp + 1000, store.serialize_cdr(log, 'rcl_interfaces/msg/Log'))
    return str(folder)


def metrics_of(folder, scenario=None):
    bs = load_series(folder, scenario)
    return bs, mark_missing(compute_metrics(bs.series), bs.missing)


def test_a_foreign_mcap_bag_gives_the_metrics_of_our_bag(run):
    ours = run['ours_m']
    ref = compute_metrics(run['ts'])
    bs, m = metrics_of(write_foreign(run, 'mcap'))
    assert bs.bag.reader == ROSBAGS and not bs.bag.scenario and bs.config is None
    assert '/rosout' in bs.bag.topics and '/clock' not in bs.bag.topics
    assert len(bs.series) == run['ours_len'] == len(run['ts'])   # ends at completion
    assert bs.series.complete and m['complete']
    assert np.array_equal(bs.series['t'], run['ts']['t'])            # stamps, not log times
    for key in KEY_METRICS:
        assert m[key] == pytest.approx(ours[key], rel=1e-12, abs=1e-12), key
        assert ours[key] == pytest.approx(ref[key], rel=1e-12, abs=1e-12), key
    # What a bag without the scenario cannot give is missing, with what it needs.
    assert set(m['missing']) == {'cte_rms_per_leg_m', 'cte_max_per_leg_m',
                                 'settling_after_switch_s', 'surge_through_water_mean_m_s',
                                 'surge_through_water_std_m_s', 'heading_loops',
                                 'heading_loops_per_leg'}
    assert all('--scenario' in why for why in m['missing'].values())
    assert 'missing' not in ours


def test_a_sqlite3_bag_reads_the_same(run):
    bs, m = metrics_of(write_foreign(run, 'sqlite', storage=StoragePlugin.SQLITE3))
    ours = run['ours_m']
    assert bs.bag.storage == 'sqlite3' and len(bs.series) == len(run['ts'])
    for key in KEY_METRICS:
        assert m[key] == pytest.approx(ours[key], rel=1e-12, abs=1e-12), key


def test_y_e_is_recomputed_from_odom_and_the_path(run):
    ours = run['ours_m']
    y_e = run['ts']['y_e']
    # From /path_reference, or with the scenario from the waypoint-manager core: eq. (6) as
    # the guidance computes it.
    folder = write_foreign(run, 'pref', drop={'/cross_track_error'}, keep={'/path_reference'})
    bs, m = metrics_of(folder)
    assert bs.sources['y_e'] == 'recomputed from /odom and /path_reference (eq. 6)'
    assert np.max(np.abs(bs.series['y_e'] - y_e)) < 1e-9
    folder = write_foreign(run, 'no_cte', drop={'/cross_track_error'})
    bs, m = metrics_of(folder, 'paper_straight')
    assert 'scenario paper_straight' in bs.sources['y_e'] and 'missing' not in m
    assert np.max(np.abs(bs.series['y_e'] - y_e)) < 1e-9
    for key in KEY_METRICS + ('settling_after_switch_s',):
        assert m[key] == pytest.approx(ours[key], rel=1e-9), key
    # From the latched /path alone (points 0.5 m apart; a segment switches as it ends, not by
    # the circle of acceptance): the same y_e except after the leg switches, where the
    # guidance still measures from the previous leg. Measured: 6.9 % of the samples, all
    # within 60 s of a switch; RMS after the approach 0.662 m against 0.721 m.
    bs, m = metrics_of(folder)
    assert "differs from the guidance's y_e" in bs.sources['y_e']
    diff = np.flatnonzero(np.abs(bs.series['y_e'] - y_e) > 1e-9)
    assert len(diff) < 0.08 * len(y_e)
    switch_t = run['ts']['t'][np.flatnonzero(np.diff(run['ts']['leg'])) + 1]
    after = bs.series['t'][diff][:, None] - switch_t[None, :]
    assert np.all(np.any((after >= -10.0) & (after <= 60.0), axis=1))
    assert m['cte_rms_after_approach_m'] == pytest.approx(0.662, rel=0.02)


def test_missing_topics_are_reported_with_the_topic_they_need(run, tmp_path, capsys):
    folder = write_foreign(run, 'bare', drop={'/rudder_angle', '/rudder_cmd', '/heading_ref',
                                              '/mission_complete', '/path',
                                              '/cross_track_error'})
    out = tmp_path / 'm.json'
    assert analyze_bag.main([folder, '--json', str(out)]) == 0
    text = capsys.readouterr().out
    m = json.loads(out.read_text())['bare']
    need = {'rudder_mean_abs_deg': '/rudder_angle', 'rudder_saturated_share': '/rudder_cmd',
            'heading_error_rms_deg': '/heading_ref', 'time_to_complete_s': '/mission_complete',
            'complete': '/mission_complete', 'cte_rms_after_approach_m': '/cross_track_error'}
    for key, topic in need.items():
        assert key not in m, key
        assert topic in m['missing'][key], key
        line = next(ln for ln in text.splitlines() if ln.split()[:1] == [key])
        assert 'missing: needs' in line and topic in line
    # What the odometry alone gives is there.
    assert m['speed_over_ground_mean_m_s'] == pytest.approx(
        compute_metrics(run['ts'])['speed_over_ground_mean_m_s'], rel=1e-3)


def test_undecodable_odom_gives_one_line(run, capsys):
    folder = write_foreign(run, 'bad_odom', corrupt=('/odom', 5))
    assert analyze_bag.main([folder]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and 'Traceback' not in err
    assert '/odom message 5' in err and 'cannot be decoded' in err


def test_replay_says_what_it_needs(run, capsys):
    folder = write_foreign(run, 'replay')
    assert analyze_bag.main([folder, '--replay']) == 1
    out = capsys.readouterr()
    assert 'cannot replay: the bag stores no scenario (give --scenario FILE)' in out.out
    bs = load_series(folder, 'paper_straight')
    r = replay_guidance(bs)
    assert r['samples_compared'] == len(run['ts'])
    assert r['heading_ref_max_abs_diff_rad'] < 1e-12 and r['rudder_cmd_max_abs_diff_rad'] < 1e-12
    folder = write_foreign(run, 'replay_nocmd', drop={'/rudder_cmd'})
    assert analyze_bag.main([folder, '--replay', '--scenario', 'paper_straight']) == 1
    assert 'cannot replay: the bag has no /rudder_cmd' in capsys.readouterr().out


def test_play_bag_refuses_a_file_with_only_the_magic(tmp_path, capsys):
    f = tmp_path / 'magic.mcap'
    f.write_bytes(MCAP_MAGIC)
    assert play_bag.main([str(f)]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and 'no MCAP header record' in err
