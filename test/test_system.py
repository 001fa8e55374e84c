"""
System tests: real processes talking over DDS.

Two lockstep missions run once for the module: paper_straight over its first three legs and
paper_curved over its first three segments, each recorded to a bag (ILOS in a cross current
through a leg switch runs in test_ros_integration, as one of two namespaced vessels); the
tests compare them with the in-process runner (the straight one with a node stalled in it:
test/stall.py) and with rosbag2's
conventions (and Foxglove's and rosbags' readers), and check what happens to bad bags, a
killed node and `ros2 run`. Every process runs with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
(scripts/with_env.sh, and run_mission claims its own ROS_DOMAIN_ID).
"""

import json
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import psutil
import pytest
import yaml
from mcap.reader import make_reader
from mcap.writer import Writer

from ship_bags.bag_reader import read_bag
from ship_bringup import dds_shm
from ship_bags.bag_recorder import TOPICS as RECORDED
from ship_lab.replay import load_series, replay_guidance
from ship_bags.msg_schema import message_definition, type_hash
from ship_mission.closed_loop import run_batch
from ship_mission.metrics import compute_metrics
from ship_mission.suite_config import load_config

from ship_common.registry import every_step_topics
from stall import run_with_a_stall

# One message per state; /shaft_speed is published per step between two states (one fewer).
PER_STEP = tuple(t for t in every_step_topics() if t != '/shaft_speed')
ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BAGCHECK = os.path.join(ROOT, 'tools', 'bagcheck')
PAPER = ('straight', 'curved')     # the two paper missions of the module's fixture
# States the missions have at least (measured 2813 and 2632).
MIN_STATES = {'straight': 2700, 'curved': 2500}
PAPER_WAYPOINTS = ('waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0, 200.0, 22.0, 280.0, '
                   '5.0, 360.0, 20.0, 440.0, 18.0]')


def run(cmd, timeout=300, **kw):
    return subprocess.run(cmd, env=kw.pop('env', ENV), capture_output=True, text=True,
                          timeout=timeout, **kw)


def _scenario(folder, name, base, *edits):
    """Write ``base``'s scenario file with each (old, new) replaced (each old there once)."""
    with open(load_config(base).path) as f:
        text = f.read()
    for old, new in edits:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = os.path.join(folder, name + '.yaml')
    with open(path, 'w') as f:
        f.write(text)
    return path


def straight_scenario(folder):
    """
    paper_straight through its first four waypoints: three legs, two leg switches.

    Measured in-process: complete at 281.2 s (2813 states instead of the whole mission's
    5866); the whole paper mission's result is pinned in-process (ship_mission's test_batch)
    and reproduced over DDS by ``make demo``.
    """
    return _scenario(folder, 'paper_straight_3legs', 'paper_straight', (
        PAPER_WAYPOINTS, 'waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0, 200.0, 22.0]'))


def curved_scenario(folder):
    """
    paper_curved through its first four waypoints: the spline's first three segments.

    Measured in-process: the same leg switches as the whole mission (169.2 s and 221.1 s),
    complete at 263.1 s (2632 states instead of 5703).
    """
    return _scenario(folder, 'paper_curved_3legs', 'paper_curved', (
        PAPER_WAYPOINTS, 'waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0, 200.0, 22.0]'))


def ilos_scenario(folder):
    """
    ILOS in cross_current over its first two legs, started at (100, 22) m (NED).

    Measured in-process: the leg switch at 34.6 s, complete at 141.3 s (1414 states); not
    restarting y_int at the switch would change psi_d by up to 0.072 rad.
    """
    return _scenario(folder, 'ilos_cross', 'cross_current',
                     ('guidance_law: vector_field', 'guidance_law: ilos'),
                     (PAPER_WAYPOINTS, 'waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0]'),
                     ('    x0: 0.0 ', '    x0: 100.0 '), ('    y0: 0.0 ', '    y0: 22.0 '))


def one_leg_scenario(folder, law='ilos'):
    """
    cross_current over its first leg from (80, 15) m (NED), with ``law``: a short mission.

    Measured in-process with ILOS: complete at 88.6 s (887 states).
    """
    return _scenario(folder, 'one_leg_%s' % law, 'cross_current',
                     ('guidance_law: vector_field', 'guidance_law: %s' % law),
                     (PAPER_WAYPOINTS, 'waypoints_ned: [40.0, 20.0, 120.0, 25.0]'),
                     ('    x0: 0.0 ', '    x0: 80.0 '), ('    y0: 0.0 ', '    y0: 15.0 '))


@pytest.fixture(scope='module')
def missions(tmp_path_factory):
    base = tmp_path_factory.mktemp('missions')
    out = {}
    # Two paper missions, over their first three legs or segments (straight_scenario,
    # curved_scenario: the lockstep equality does not depend on the length, and the whole
    # missions cost 60 s more): each is compared with the in-process runner to 1e-9, which
    # also shows a lockstep run is deterministic (a second, identical run was dropped). Each
    # runs to completion, so that the sim halts and the bag ends cleanly (a stop at a time
    # limit cuts the last states unevenly). One after the other: the missions are CPU-bound
    # (1.7 cores each), so three at once saved only 9 % and loaded the end of each run.
    # The straight one has vf_guidance stopped in it for longer than the sim's lockstep timeout
    # (test/stall.py): its equality with the in-process runner also shows that the sim waits
    # for the command of each state.
    for key, scenario in (('straight', straight_scenario(str(base))),
                          ('curved', curved_scenario(str(base)))):
        bag = str(base / key)
        t0 = time.monotonic()
        cmd = ['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario', scenario, '--bag',
               bag, '--quiet']
        proc = run_with_a_stall(cmd, ENV) if key == 'straight' else run(cmd)
        out[key] = {'bag': bag, 'proc': proc, 'wall': time.monotonic() - t0,
                    'scenario': scenario}
        print(key, '%.1f s' % out[key]['wall'], proc.stdout, proc.stderr)
    return out


def test_the_straight_mission_had_a_node_stalled_in_it(missions):
    proc = missions['straight']['proc']
    assert proc.waited, (proc.stopped_at, proc.stdout, proc.stderr)
    # Well before its end (2813 states in-process), so that states followed the stall.
    assert 1.0 < proc.stopped_at < 250.0, proc.stopped_at


def test_missions_complete_over_dds(missions):
    for key in PAPER:
        m = missions[key]
        assert m['proc'].returncode == 0, (key, m['proc'].stdout, m['proc'].stderr)
        assert 'mission complete' in m['proc'].stdout


@pytest.mark.parametrize('key', ['straight', 'curved'])
def test_trajectory_matches_the_in_process_runner(missions, key):
    ros = load_series(missions[key]['bag']).series
    ref = run_batch(load_config(missions[key]['scenario']))
    assert len(ros) == len(ref)
    assert ref['leg'][-1] >= 2                          # through two leg switches at least
    # The same cores in the same order; the only difference is the ENU/quaternion round trip
    # of the messages (about 1e-13 measured). Tolerance 1e-9.
    for col in ('x', 'y', 'psi', 'r', 'delta', 'delta_c', 'y_e', 'psi_d'):
        assert np.max(np.abs(ros[col] - ref[col])) < 1e-9, col
    assert ros.complete and ref.complete


def test_no_message_lost_in_lockstep(missions):
    for key in PAPER:
        bag = read_bag(missions[key]['bag'])
        assert bag.metadata['custom_data']['placement'] == 'exact', bag.metadata['custom_data']
        counts = {t: bag.count(t) for t in PER_STEP}
        # one message per control step on every per-step topic; the sim may have made one or
        # two steps past completion before its halt arrived, on every topic alike
        assert len(set(counts.values())) == 1, counts
        states = len(load_series(missions[key]['bag']).series)
        assert states <= counts['/odom'] <= states + 2
        assert bag.count('/path') == 1
        assert bag.count('/mission_complete') == 2        # false, then true
        assert bag.count('/diagnostics') > 0


def test_bag_follows_rosbag2_conventions(missions):
    folder = missions['straight']['bag']
    with open(os.path.join(folder, 'metadata.yaml')) as f:
        info = yaml.safe_load(f)['rosbag2_bagfile_information']
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['ros_distro'] == 'jazzy'
    assert info['custom_data']['closed_cleanly'] == 'true'
    assert info['custom_data']['scenario_name'] == 'paper_straight_3legs'
    mcap_path = os.path.join(folder, info['relative_file_paths'][0])
    assert os.path.basename(mcap_path) == os.path.basename(folder) + '_0.mcap'
    with open(mcap_path, 'rb') as f:
        reader = make_reader(f)
        header = reader.get_header()
        summary = reader.get_summary()
    assert header.profile == 'ros2'
    stats = summary.statistics
    by_topic = {ch.topic: stats.channel_message_counts[cid]
                for cid, ch in summary.channels.items()}
    meta_counts = {t['topic_metadata']['name']: t['message_count']
                   for t in info['topics_with_message_count']}
    assert by_topic == meta_counts
    assert info['message_count'] == stats.message_count
    assert info['duration']['nanoseconds'] == stats.message_end_time - stats.message_start_time
    assert info['starting_time']['nanoseconds_since_epoch'] == stats.message_start_time
    for cid, ch in summary.channels.items():
        schema = summary.schemas[ch.schema_id]
        assert ch.message_encoding == 'cdr'
        assert schema.encoding == 'ros2msg'
        assert schema.data.decode() == message_definition(schema.name)
        assert ch.metadata['topic_type_hash'] == type_hash(schema.name)
        assert ch.metadata['topic_type_hash'].startswith('RIHS01_')
        qos = yaml.safe_load(ch.metadata['offered_qos_profiles'])
        assert qos and all(q['reliability'] == 'reliable' for q in qos)
        expect = 'transient_local' if RECORDED[ch.topic][1] else 'volatile'   # latched?
        assert all(q['durability'] == expect for q in qos), ch.topic
        topic_meta = next(t['topic_metadata'] for t in info['topics_with_message_count']
                          if t['topic_metadata']['name'] == ch.topic)
        assert topic_meta['type'] == schema.name
        assert topic_meta['type_description_hash'] == ch.metadata['topic_type_hash']
        assert topic_meta['offered_qos_profiles'] == qos
    odom = next(s for s in summary.schemas.values() if s.name == 'nav_msgs/msg/Odometry')
    text = odom.data.decode()
    # rosbag2 labels each dependency as the fields spell it: pkg/Type, no /msg/.
    assert ('\n' + '=' * 80 + '\nMSG: std_msgs/Header\n') in text
    assert '\nMSG: geometry_msgs/PoseWithCovariance\n' in text
    assert 'MSG: std_msgs/msg/' not in text


@pytest.mark.skipif(not os.path.isdir(os.path.join(BAGCHECK, 'node_modules')),
                    reason='tools/bagcheck not installed (scripts/setup.sh needs node and npm)')
def test_every_mission_bag_decodes_with_foxglove_parsers(missions):
    # @mcap/core, @foxglove/rosmsg (ros2: true), @foxglove/rosmsg2-serialization: every
    # message of every channel, as Foxglove reads them.
    for key in PAPER:
        m = missions[key]
        mcap_path = os.path.join(m['bag'], key + '_0.mcap')
        proc = run(['node', os.path.join(BAGCHECK, 'bagcheck.js'), mcap_path], timeout=120)
        assert proc.returncode == 0, (key, proc.stdout[-2000:], proc.stderr)
        report = json.loads(proc.stdout)
        assert report['complete'] and not report['errors']
        bag = read_bag(m['bag'])
        assert {t: v['count'] for t, v in report['topics'].items()} == {
            t: bag.count(t) for t in bag.topics}
        assert report['topics']['/odom']['count'] > MIN_STATES[key]
        assert report['topics']['/diagnostics']['count'] > 0


def test_every_mission_bag_decodes_with_rosbags(missions):
    # An independent Python reader: rosbags checks each RIHS01 hash against the stored
    # definition text and deserializes every message with a typestore built from it.
    from pathlib import Path

    from rosbags.highlevel import AnyReader
    for key in PAPER:
        m = missions[key]
        counts = {}
        with AnyReader([Path(m['bag'])]) as reader:
            for conn, _, raw in reader.messages():
                reader.deserialize(raw, conn.msgtype)
                counts[conn.topic] = counts.get(conn.topic, 0) + 1
            assert {c.topic: c.msgcount for c in reader.connections} == counts, key
        # Every recorded topic but /outside_changes: nothing changed these missions from outside.
        assert set(counts) == set(RECORDED) - {'/outside_changes'} and counts['/path'] == 1, key


def test_scenario_is_stored_in_the_bag(missions):
    bag = read_bag(missions['straight']['bag'])
    assert bag.scenario['scenario_name'] == 'paper_straight_3legs'
    assert bag.scenario['model_variant'] == 'literal'
    assert bag.scenario['guidance_law'] == 'vector_field'
    assert 'beta_c = 180 deg' in bag.scenario['scenario_yaml']
    assert bag.scenario['software'].startswith('vf-path-following ')


@pytest.mark.parametrize('key', ['straight', 'curved'])
def test_guidance_replay_reproduces_the_recorded_commands(missions, key):
    r = replay_guidance(load_series(missions[key]['bag']))
    assert r['samples_compared'] > MIN_STATES[key]
    assert r['heading_ref_max_abs_diff_rad'] < 1e-9
    assert r['rudder_cmd_max_abs_diff_rad'] < 1e-9


def test_bag_metrics_equal_the_in_process_metrics(missions):
    bag_m = compute_metrics(load_series(missions['straight']['bag']).series)
    ref_m = compute_metrics(run_batch(load_config(missions['straight']['scenario'])))
    for key in ('time_to_complete_s', 'cte_rms_after_approach_m', 'cte_max_after_approach_m',
                'rudder_saturated_share', 'heading_error_rms_deg'):
        assert bag_m[key] == pytest.approx(ref_m[key], abs=1e-9), key


def test_analyze_bag_cli_writes_json_and_figures(missions, tmp_path):
    out = tmp_path / 'report'
    proc = run(['ros2', 'run', 'ship_lab', 'analyze_bag', missions['straight']['bag'],
                missions['curved']['bag'], '--json', str(out / 'm.json'), '--out',
                str(out)])
    assert proc.returncode == 0, proc.stderr
    import json
    m = json.loads((out / 'm.json').read_text())
    assert set(m) == {'paper_straight_3legs', 'paper_curved_3legs'}
    assert m['paper_straight_3legs']['guidance_law'] == 'vector_field'
    assert 'guidance_law                     vector_field' in proc.stdout
    # The CLI's numbers are the library's, for each bag.
    for key, name in zip(PAPER, ('paper_straight_3legs', 'paper_curved_3legs')):
        want = compute_metrics(load_series(missions[key]['bag']).series)
        for k in ('complete', 'samples', 'time_to_complete_s', 'cte_rms_after_approach_m',
                  'rudder_saturated_share'):
            assert m[name][k] == pytest.approx(want[k], rel=1e-12), (name, k)
    for name in ('fig5_trajectory', 'fig6_heading_speed', 'fig7_course_crab',
                 'fig8_cte_rudder'):
        png = out / (name + '.png')
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n' and png.stat().st_size > 20000


def test_truncated_bag_is_read_up_to_the_cut(missions, tmp_path):
    src = missions['straight']['bag']
    cut = tmp_path / 'cut'
    cut.mkdir()
    name = os.path.basename(src) + '_0.mcap'
    data = open(os.path.join(src, name), 'rb').read()
    (cut / 'cut_0.mcap').write_bytes(data[:int(len(data) * 0.6)])
    full = read_bag(src)
    part = read_bag(str(cut))
    assert full.complete and not part.complete and 'fallback' in part.reader
    assert 0.4 * len(full.messages) < len(part.messages) < 0.75 * len(full.messages)
    # Every message read is one of the originals.
    assert set(part.messages) <= set(full.messages)
    proc = run(['ros2', 'run', 'ship_lab', 'analyze_bag', str(cut)])
    assert proc.returncode == 0, proc.stderr
    assert 'not closed cleanly' in proc.stdout


def _one_line_error(proc):
    assert proc.returncode == 2
    assert 'Traceback' not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1, proc.stderr
    return proc.stderr


def test_bad_bags_give_a_one_line_error(tmp_path):
    assert 'no such bag' in _one_line_error(run(['ros2', 'run', 'ship_lab', 'analyze_bag',
                                                 str(tmp_path / 'missing')]))
    junk = tmp_path / 'junk.mcap'
    junk.write_bytes(b'this is not an mcap file at all')
    assert 'not an MCAP file' in _one_line_error(run(['ros2', 'run', 'ship_lab',
                                                      'analyze_bag', str(junk)]))
    wrong = tmp_path / 'wrong.mcap'
    with open(wrong, 'wb') as f:
        w = Writer(f)
        w.start(profile='ros1', library='test')
        w.finish()
    assert "profile is 'ros1'" in _one_line_error(run(['ros2', 'run', 'ship_lab',
                                                       'analyze_bag', str(wrong)]))
    empty = tmp_path / 'noodom.mcap'
    with open(empty, 'wb') as f:
        w = Writer(f)
        w.start(profile='ros2', library='test')
        sid = w.register_schema('std_msgs/msg/Float64', 'ros2msg', b'float64 data\n')
        cid = w.register_channel('/x', 'cdr', sid, {'offered_qos_profiles': ''})
        w.add_message(cid, 0, b'\x00\x01\x00\x00' + bytes(8), 0)
        w.finish()
    assert 'no /odom topic' in _one_line_error(run(['ros2', 'run', 'ship_lab',
                                                    'analyze_bag', str(empty)]))
    (tmp_path / 'emptydir').mkdir()
    err = _one_line_error(run(['ros2', 'run', 'ship_lab', 'analyze_bag',
                               str(tmp_path / 'emptydir')]))
    assert 'no .mcap or .db3 file' in err


def test_play_bag_republishes_the_recording(missions):
    from std_msgs.msg import Float64

    from ship_testing.node_harness import RosHarness
    bag = missions['curved']['bag']                    # the shorter bag (2632 messages)
    expected = read_bag(bag).count('/cross_track_error')
    with RosHarness() as h:
        from rclpy.qos import HistoryPolicy, QoSProfile
        got = h.listen(Float64, '/cross_track_error', QoSProfile(history=HistoryPolicy.KEEP_ALL))
        env = dict(ENV, ROS_DOMAIN_ID=str(h.context.get_domain_id()))
        proc = subprocess.Popen(['ros2', 'run', 'ship_bags', 'play_bag', bag, '--rate', '0',
                                 '--topics', '/cross_track_error', '--wait-subscribers', '3'],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                text=True)
        assert h.spin_until(lambda: len(got) >= expected or proc.poll() is not None, 60)
        # play_bag exits once every message is acknowledged; taking them all from the
        # reader's queue can take a while on a loaded machine.
        h.spin_until(lambda: len(got) >= expected, 60)
        out, err = proc.communicate(timeout=30)
    assert proc.returncode == 0, err
    assert len(got) == expected
    ys = load_series(bag).series['y_e']
    assert got[0].data == pytest.approx(ys[0])


def test_killing_a_node_stops_the_mission_and_leaves_no_process(tmp_path):
    proc = subprocess.Popen(['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario',
                             'paper_straight', '--no-bag', '--quiet'], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sup = psutil.Process(proc.pid)
    deadline = time.monotonic() + 60
    victim = None
    while time.monotonic() < deadline and victim is None:
        time.sleep(0.5)
        for child in sup.children(recursive=True):
            if 'guidance_node' in ' '.join(child.cmdline()):
                victim = child
    assert victim is not None, 'vf_guidance never started'
    time.sleep(4.0)                                     # mid-mission
    family = sup.children(recursive=True)
    # Its Fast DDS shared-memory segment: a SIGKILL leaves it behind, the supervisor removes it.
    segments = dds_shm.segments_held_by({victim.pid})
    assert segments, 'vf_guidance holds no shared-memory segment'
    victim.kill()
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1
    assert 'vf_guidance exited' in err
    gone, alive = psutil.wait_procs(family, timeout=10)
    assert not alive, [p.cmdline() for p in alive]
    left = [s for s in segments if os.path.exists(os.path.join(dds_shm.SHM_DIR, s))
            or os.path.exists(os.path.join(dds_shm.SHM_DIR, s + dds_shm.LOCK_SUFFIX))]
    assert left == [], left


def test_bad_scenario_value_is_refused_before_anything_starts(tmp_path):
    with open(load_config('paper_straight').path) as f:
        text = f.read().replace('delta: 6.5 ', 'delta: -1.0 ')
    bad = tmp_path / 'bad.yaml'
    bad.write_text(text)
    proc = run(['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario', str(bad),
                '--no-bag'], timeout=60)
    assert proc.returncode == 2
    assert 'delta: must be > 0, got -1' in proc.stderr


def test_node_refuses_a_bad_parameter_at_start():
    proc = run(['ros2', 'run', 'vf_guidance', 'guidance_node', '--ros-args', '-p',
                'theta_gain:=-0.5'], timeout=60)
    assert proc.returncode == 2
    assert 'Traceback' not in proc.stderr
    assert 'parameter refused' in proc.stderr and 'theta_gain' in proc.stderr
    assert 'out of range' in proc.stderr
    # A value inside the descriptor's range that the core refuses: our message.
    proc = run(['ros2', 'run', 'vf_guidance', 'guidance_node', '--ros-args', '-p',
                'delta:=0.0'], timeout=60)
    assert proc.returncode == 2 and 'delta: must be > 0, got 0' in proc.stderr


def test_ros2_run_follows_ros2cli():
    proc = run(['ros2', 'run', 'no_such_package', 'x'], timeout=30)
    assert proc.returncode == 1 and "Package 'no_such_package' not found" in proc.stderr
    proc = run(['ros2', 'run', 'vf_guidance', 'no_such_exe'], timeout=30)
    assert proc.returncode == 1 and 'No executable found' in proc.stderr
    exe = shutil.which('ros2')
    assert exe and os.path.dirname(exe) == os.path.dirname(sys.executable)


def test_a_bag_whose_recorder_was_killed_still_opens(tmp_path):
    bag = str(tmp_path / 'killed')
    proc = subprocess.Popen(['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario',
                             'paper_straight', '--bag', bag, '--quiet'], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sup = psutil.Process(proc.pid)
    recorder = None
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline and recorder is None:
        time.sleep(0.5)
        recorder = next((c for c in sup.children(recursive=True)
                         if 'bag_recorder' in ' '.join(c.cmdline())), None)
    assert recorder is not None
    # A few chunks into the mission (32 KiB before compression each; about 400 B a state).
    mcap = os.path.join(bag, 'killed_0.mcap')
    deadline = time.monotonic() + 90
    while time.monotonic() < deadline and not (
            os.path.exists(mcap) and os.path.getsize(mcap) > 150_000):
        time.sleep(0.2)
    recorder.kill()
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 1 and 'recorder exited' in err
    contents = read_bag(bag)
    assert not contents.complete
    assert contents.count('/odom') > 250
    res = run(['ros2', 'run', 'ship_lab', 'analyze_bag', bag])
    assert res.returncode == 0, res.stderr
    assert 'not closed cleanly' in res.stdout


def test_a_stalled_recorder_never_yields_bag_written_for_an_incomplete_bag(tmp_path):
    """The recorder stopped (SIGSTOP) mid-mission and continued once the chain has exited."""
    scenario = one_leg_scenario(str(tmp_path))
    bag = str(tmp_path / 'stalled')
    proc = subprocess.Popen(['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario',
                             scenario, '--bag', bag, '--quiet'], env=ENV,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    sup = psutil.Process(proc.pid)
    chain = ('ship_sim_node', 'autopilot_node', 'guidance_node', 'waypoint_manager_node')

    def children(names):
        out = []
        for c in sup.children(recursive=True):
            try:
                cmd = ' '.join(c.cmdline())
            except psutil.Error:     # gone, or a zombie: not running
                continue
            out += [c] if any(n in cmd for n in names) else []
        return out
    recorder = []
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not recorder:
        time.sleep(0.2)
        recorder = children(('bag_recorder',))
    assert recorder
    # Stopped once states are being recorded (the first chunk is on the disk).
    mcap = os.path.join(bag, 'stalled_0.mcap')
    while time.monotonic() < deadline and not (
            os.path.exists(mcap) and os.path.getsize(mcap) > 20_000):
        time.sleep(0.05)
    recorder[0].suspend()
    try:
        while time.monotonic() < deadline + 120 and children(chain):
            time.sleep(0.1)
    finally:
        recorder[0].resume()
    out, err = proc.communicate(timeout=120)
    print(out, err)
    assert proc.returncode == 1, (out, err)
    assert 'bag written' not in out
    assert 'is not complete' in err
    with open(os.path.join(bag, 'metadata.yaml')) as f:
        custom = yaml.safe_load(f)['rosbag2_bagfile_information']['custom_data']
    if custom['closed_cleanly'] == 'true':
        # Closed after it was continued: whatever it lacks at the end, the bag names.
        want = [int(round(float(t) * 1e9)) for t in run_batch(load_config(scenario)).data['t']]
        have = sorted(t for t, _d in read_bag(bag).of('/odom'))
        after = [s for s in want if s > have[-1]]
        if after:
            rep = json.loads(custom['placement_report'])
            assert custom['placement'] == 'inexact'
            tail = rep['missing_tail']
            # From the state after the bag's last to the sim's last (which halts at the state
            # the completion reached it, the runner's last or the one after it).
            assert tail['first_ns'] == after[0]
            assert tail['last_ns'] in (after[-1], after[-1] + 100_000_000)
            assert tail['count'] == (tail['last_ns'] - tail['first_ns']) // 100_000_000 + 1
