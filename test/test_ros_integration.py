"""
System tests of issue 16: namespaces, best-effort sources, managed nodes, the ros2 verbs.

Real processes over DDS on this machine (LOCALHOST discovery). Two missions run at once in two
namespaces on one ROS_DOMAIN_ID and each equals its in-process run; a best-effort /odom source
drives a mission to completion; the ros2 verbs are run against a live suite (a realtime
mission), the refusals included, and the autopilot is deactivated through its lifecycle.
"""

import asyncio
import json
import os
import re
import signal
import struct
import subprocess
import sys
import time

import numpy as np
import pytest
import yaml

from ship_bags.bag_reader import read_bag
from ship_lab.replay import load_series
from ship_common import domains
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config

ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'test'))
from test_system import ilos_scenario, one_leg_scenario  # noqa: E402

#: A deadline only a hung process reaches (a mission here takes 20-90 s of wall time).
HANG = 600


def run(cmd, env=None, timeout=HANG):
    return subprocess.run(cmd, env=env or ENV, capture_output=True, text=True, timeout=timeout)


def mission_cmd(scenario, *extra):
    return ['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario', scenario, '--quiet',
            *extra]


def assert_equals_in_process(bag, scenario):
    ros = load_series(bag).series
    ref = run_batch(load_config(scenario))
    assert len(ros) == len(ref) and ros.complete and ref.complete
    for col in ('x', 'y', 'psi', 'r', 'delta', 'delta_c', 'y_e', 'psi_d'):
        assert np.max(np.abs(ros[col] - ref[col])) < 1e-9, col


@pytest.fixture(scope='module')
def vessels(tmp_path_factory):
    """Two missions at once in /vessel1 and /vessel2 on one claimed domain, each with a bag."""
    base = tmp_path_factory.mktemp('vessels')
    domain = domains.claim_domain_id()      # held by this process: nobody else joins it
    runs = {'vessel1': one_leg_scenario(str(base), 'vector_field'),
            'vessel2': ilos_scenario(str(base))}
    procs = {}
    try:
        for ns, scenario in runs.items():
            procs[ns] = subprocess.Popen(
                mission_cmd(scenario, '--namespace', ns, '--domain-id', str(domain), '--bag',
                            str(base / ns)), env=ENV, stdout=subprocess.PIPE,
                stderr=subprocess.PIPE, text=True)
        out = {}
        for ns, p in procs.items():
            stdout, stderr = p.communicate(timeout=HANG)
            out[ns] = {'rc': p.returncode, 'stdout': stdout, 'stderr': stderr,
                       'bag': str(base / ns), 'scenario': runs[ns]}
            print(ns, stdout, stderr)
        yield domain, out
    finally:
        for p in procs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
        domains.release_domain_id(domain)


def test_two_namespaced_missions_share_a_domain_and_equal_the_in_process_runner(vessels):
    domain, out = vessels
    for ns, m in out.items():
        assert m['rc'] == 0, (ns, m['stdout'], m['stderr'])
        assert 'ROS_DOMAIN_ID=%d, namespace /%s' % (domain, ns) in m['stdout']
        assert 'mission complete' in m['stdout']
        assert_equals_in_process(m['bag'], m['scenario'])
        bag = read_bag(m['bag'])
        assert bag.metadata['custom_data']['namespace'] == '/' + ns
        assert bag.scenario['namespace'] == '/' + ns


def test_a_law_with_state_matches_the_in_process_runner(vessels):
    # ILOS (integral state, dt from the stamps, restarted at each leg switch) over DDS in a
    # cross current through a leg switch (ilos_scenario, vessel2), against the in-process
    # runner: the node and the runner pass the same state through the same function.
    m = vessels[1]['vessel2']
    ros = load_series(m['bag']).series
    ref = run_batch(load_config(m['scenario']))
    assert ros.meta['guidance_law'] == 'ilos'
    assert len(ros) == len(ref) and ros.complete and ref.complete
    assert ref['leg'][-1] >= 1                          # a leg switch happened
    for col in ('x', 'y', 'psi', 'delta_c', 'y_e', 'psi_d'):
        assert np.max(np.abs(ros[col] - ref[col])) < 1e-9, col
    # The mission shows the restart: without it psi_d differs (measured up to 0.072 rad).
    kept = run_batch(load_config(m['scenario'], {'vf_guidance': {'reset_on_leg_switch': False}}))
    k = min(len(ros), len(kept))
    assert np.max(np.abs(ros['psi_d'][:k] - kept['psi_d'][:k])) > 0.05


def test_the_same_namespace_twice_on_one_domain_is_refused():
    domain = domains.claim_domain_id()
    try:
        assert domains.lock_domain_id(domain, '/vessel1')
        proc = run(mission_cmd('paper_straight', '--namespace', 'vessel1', '--domain-id',
                               str(domain), '--no-bag'))
        assert proc.returncode == 2
        assert 'namespace /vessel1 is in use by another mission' in proc.stderr
        bad = run(mission_cmd('paper_straight', '--namespace', '2bad', '--no-bag'))
        assert bad.returncode == 2 and "invalid namespace '2bad'" in bad.stderr
    finally:
        domains.release_domain_id(domain)


def test_ros2_bag_info_prints_what_rosbag2_would(vessels):
    _domain, out = vessels
    bag = out['vessel1']['bag']
    proc = run(['ros2', 'bag', 'info', bag])
    assert proc.returncode == 0, proc.stderr
    with open(os.path.join(bag, 'metadata.yaml'), encoding='utf-8') as f:
        meta = yaml.safe_load(f)['rosbag2_bagfile_information']
    lines = proc.stdout.split('\n')
    assert lines[0] == ''
    fields = {line[:19].strip(' :'): line[19:] for line in lines[1:] if line[:19].strip()}
    assert fields['Files'] == meta['relative_file_paths'][0]
    assert fields['Storage id'] == 'mcap'
    assert fields['ROS Distro'] == meta.get('ros_distro', 'unknown')
    ns = meta['duration']['nanoseconds']
    assert fields['Duration'] == '%d.%09ds' % divmod(ns, 10**9)
    start = meta['starting_time']['nanoseconds_since_epoch']
    assert fields['Start'].endswith('(%d.%09d)' % divmod(start, 10**9))
    assert fields['Messages'] == str(meta['message_count'])
    topics = [line.strip() for line in lines if '| Serialization Format: ' in line]
    want = sorted('Topic: %s | Type: %s | Count: %d | Serialization Format: cdr'
                  % (t['topic_metadata']['name'], t['topic_metadata']['type'],
                     t['message_count']) for t in meta['topics_with_message_count'])
    assert [t.replace('Topic information: ', '') for t in topics] == want
    assert lines[-3:] == ['Service:           0', 'Service information: ', '']
    missing = run(['ros2', 'bag', 'info', bag + '-nothere'])
    assert missing.returncode == 1 and 'does not exist' in missing.stderr


def test_a_best_effort_odometry_source_drives_a_mission_to_completion(tmp_path):
    # The sim publishes /odom and /speed_through_water best effort, as an INS driver with
    # sensor-data QoS does: every subscription in auto turns best effort and says so.
    scenario = one_leg_scenario(str(tmp_path))
    with open(scenario, encoding='utf-8') as f:
        text = f.read()
    text = text.replace('ship_sim:\n  ros__parameters:\n',
                        'ship_sim:\n  ros__parameters:\n    sensor_reliability: best_effort\n', 1)
    path = str(tmp_path / 'ilos_best_effort.yaml')
    with open(path, 'w', encoding='utf-8') as f:
        f.write(text)
    logs = tmp_path / 'logs'
    proc = run(mission_cmd(path, '--bag', str(tmp_path / 'bag'), '--log-dir', str(logs)))
    assert proc.returncode == 0, (proc.stdout, proc.stderr)
    assert 'mission complete' in proc.stdout
    # The publisher is named when its node is known by then; under load the endpoint can be
    # discovered before its node's name (seen in a soak: rmw's _NODE_NAME_UNKNOWN_).
    said = ('odom: best-effort publisher (/ship_sim): subscription now best effort',
            'odom: best-effort publisher (a node not yet discovered): subscription now best '
            'effort')
    for node in ('waypoint_manager', 'vf_guidance', 'heading_autopilot', 'bag_recorder'):
        with open(logs / ('%s.log' % node), encoding='utf-8') as f:
            log = f.read()
        assert any(line in log for line in said), (node, log)
        assert '_UNKNOWN_' not in log, (node, log)
    series = load_series(str(tmp_path / 'bag')).series
    assert series.complete and len(series) > 800        # 887 states in-process


class LiveSuite:
    """A realtime mission in the background, on the domain it claimed (read from its output)."""

    def __init__(self, tmp_path, *extra):
        self.proc = subprocess.Popen(
            mission_cmd('paper_straight', '--mode', 'realtime', '--real-time-factor', '1',
                        '--log-dir', str(tmp_path), *(extra or ('--no-bag',))),
            env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        self.out = self.err = ''
        self.returncode = None
        first = self.proc.stdout.readline()
        assert 'ROS_DOMAIN_ID=' in first, (first, self.proc.stderr.read())
        self.domain = int(first.split('ROS_DOMAIN_ID=')[1].split(',')[0])
        self.env = dict(ENV, ROS_DOMAIN_ID=str(self.domain))

    def ros2(self, *args):
        return run(['ros2', *args], env=self.env)

    def verb(self, *args):
        """Run a verb that addresses a node, topic or service: it waits for it (HANG at most)."""
        return self.ros2(*args, '--timeout', str(HANG))

    def until(self, done, *args):
        """Run a listing verb until ``done(stdout)`` (evidence), failing only at HANG."""
        end = time.monotonic() + HANG
        while True:
            got = self.ros2(*args)
            if got.returncode == 0 and done(got.stdout):
                return got
            assert time.monotonic() < end and self.proc.poll() is None, (args, got)

    def close(self):
        """Stop the mission (SIGINT); keep its exit status and output."""
        if self.returncode is not None:
            return
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            self.out, self.err = self.proc.communicate(timeout=60)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.out, self.err = self.proc.communicate()
        self.returncode = self.proc.returncode


def _suite_running(suite):
    """Wait for evidence that the suite runs: the sim is active and stepping."""
    end = time.monotonic() + HANG
    while True:
        got = suite.ros2('lifecycle', 'get', '/ship_sim')
        if got.stdout.strip() == 'active [3]':
            return
        assert time.monotonic() < end and suite.proc.poll() is None, got


@pytest.fixture
def live(tmp_path):
    suite = LiveSuite(tmp_path)
    try:
        _suite_running(suite)
        yield suite
    finally:
        suite.close()


def test_the_daily_ros2_verbs_against_live_nodes(live):
    # Each verb is a process of its own that discovers the graph afresh: the listings are
    # polled until they show what the suite has (evidence), never judged after a fixed wait.
    cfg = load_config('paper_straight')
    suite_nodes = ('/ship_sim', '/waypoint_manager', '/vf_guidance', '/heading_autopilot',
                   '/mission_monitor')
    names = live.until(lambda out: all(n in out.split('\n') for n in suite_nodes),
                       'node', 'list')
    assert names.returncode == 0, names.stderr
    want = ('/odom [nav_msgs/msg/Odometry]', '/rudder_cmd [std_msgs/msg/Float64]',
            '/ground_truth [nav_msgs/msg/Odometry]',
            '/waypoints_verdict [diagnostic_msgs/msg/DiagnosticStatus]')
    live.until(lambda out: all(t in out.split('\n') for t in want), 'topic', 'list', '-t')
    info = live.until(lambda out: out.split('\n')[1:2] == ['Publisher count: 1'],
                      'topic', 'info', '/odom').stdout.split('\n')
    assert info[0] == 'Type: nav_msgs/msg/Odometry' and info[1] == 'Publisher count: 1'
    verbose = live.until(lambda out: 'Node name: ship_sim' in out,
                         'topic', 'info', '-v', '/odom').stdout
    assert 'Node name: ship_sim' in verbose and 'Reliability: RELIABLE' in verbose
    assert 'Durability: VOLATILE' in verbose and 'Endpoint type: PUBLISHER' in verbose
    echo = live.verb('topic', 'echo', '--once', '/odom')
    assert echo.returncode == 0 and echo.stdout.endswith('---\n'), echo.stderr
    msg = yaml.safe_load(echo.stdout[:-4])
    assert list(msg) == ['header', 'child_frame_id', 'pose', 'twist']
    assert msg['header']['frame_id'] == 'map' and msg['child_frame_id'] == 'base_link'
    assert list(msg['header']['stamp']) == ['sec', 'nanosec']
    assert len(msg['pose']['covariance']) == 36
    hz = live.verb('topic', 'hz', '/odom', '--times', '1').stdout.split('\n')
    assert hz[0].startswith('average rate: ') and hz[1].startswith('\tmin: ')
    get = live.verb('param', 'get', '/vf_guidance', 'delta')
    assert get.stdout == 'Double value is: %r\n' % cfg.guidance.delta, get.stderr
    law = live.verb('param', 'get', '/vf_guidance', 'guidance_law').stdout
    assert law == 'String value is: vector_field\n'
    refused = live.verb('param', 'set', '/vf_guidance', 'delta', '-1.0')
    assert refused.returncode == 1
    assert refused.stderr.startswith('Setting parameter failed: ') and 'delta' in refused.stderr
    ok = live.verb('param', 'set', '/vf_guidance', 'delta', repr(cfg.guidance.delta))
    assert ok.returncode == 0 and ok.stdout == 'Set parameter successful\n', ok.stderr
    listed = live.verb('param', 'list', '/vf_guidance').stdout.split('\n')
    assert listed[0] == '/vf_guidance:' and '  delta' in listed
    dump = yaml.safe_load(live.verb('param', 'dump', '/vf_guidance').stdout)
    assert dump['/vf_guidance']['ros__parameters']['delta'] == cfg.guidance.delta
    services = live.until(lambda out: '/vf_guidance/pause [std_srvs/srv/Trigger]' in
                          out.split('\n'), 'service', 'list', '-t')
    assert services.returncode == 0
    call = live.verb('service', 'call', '/vf_guidance/get_parameters',
                     'rcl_interfaces/srv/GetParameters', '{names: [delta]}')
    assert call.returncode == 0 and 'double_value=%r' % cfg.guidance.delta in call.stdout
    lifecycle = ['/heading_autopilot', '/ship_sim', '/vf_guidance', '/waypoint_manager']
    nodes = live.until(lambda out: out.split() == lifecycle, 'lifecycle', 'nodes')
    assert nodes.stdout.split() == lifecycle
    missing = live.ros2('param', 'get', '/no_such_node', 'delta', '--timeout', '1')
    assert missing.returncode == 1 and missing.stderr == 'Node not found\n'


@pytest.fixture
def live_with_bag(tmp_path):
    suite = LiveSuite(tmp_path, '--bag', str(tmp_path / 'bag'))
    suite.bag = str(tmp_path / 'bag')
    try:
        _suite_running(suite)
        yield suite
    finally:
        suite.close()


def test_lifecycle_set_deactivates_the_autopilot_and_the_rudder_goes_amidships(live_with_bag):
    live = live_with_bag
    assert live.verb('lifecycle', 'get', '/heading_autopilot').stdout == 'active [3]\n'
    off = live.verb('lifecycle', 'set', '/heading_autopilot', 'deactivate')
    assert off.returncode == 0 and off.stdout == 'Transitioning successful\n', off.stderr
    assert live.verb('lifecycle', 'get', '/heading_autopilot').stdout == 'inactive [2]\n'
    # Every command published after the transition answered is amidships.
    echo = live.verb('topic', 'echo', '/rudder_cmd', '--times', '3')
    assert echo.stdout == 'data: 0.0\n---\n' * 3, echo.stderr
    bad = live.verb('lifecycle', 'set', '/heading_autopilot', 'jump')
    assert bad.returncode == 1 and 'Unknown transition requested' in bad.stderr
    on = live.verb('lifecycle', 'set', '/heading_autopilot', 'activate')
    assert on.returncode == 0 and on.stdout == 'Transitioning successful\n'
    assert live.verb('lifecycle', 'get', '/heading_autopilot').stdout == 'active [3]\n'
    # A parameter set from outside is taken (steering all but off), and like the
    # transitions it is in run_mission's output.
    low = live.verb('param', 'set', '/heading_autopilot', 'delta_max', '0.001')
    assert low.returncode == 0, low.stderr
    live.close()
    said = [line for line in live.err.split('\n') if 'changed from outside' in line]
    assert any('/heading_autopilot lifecycle: deactivating -> inactive' in line
               for line in said), live.err
    assert any('/heading_autopilot lifecycle: activating -> active' in line
               for line in said), live.err
    assert any('/heading_autopilot parameter: delta_max = 0.001' in line
               for line in said), live.err
    assert '3 changes from outside during the mission' in live.err
    # The bag holds them: in its metadata and as /outside_changes messages.
    bag = read_bag(live.bag)
    noted = json.loads(bag.metadata['custom_data']['outside_changes'])
    assert [(c['node'], c['kind']) for c in noted] == (
        [('/heading_autopilot', 'lifecycle')] * 2 + [('/heading_autopilot', 'parameter')])
    assert noted[2]['detail'] == 'delta_max = 0.001' and noted[2]['t'] > 0.0
    from rclpy.serialization import deserialize_message
    from std_msgs.msg import String
    topic = [json.loads(deserialize_message(data, String).data)
             for t, _, data in bag.messages if t == '/outside_changes']
    assert topic == noted


def test_a_locked_suite_refuses_every_change_from_outside(tmp_path):
    suite = LiveSuite(tmp_path, '--no-bag', '--locked')
    try:
        _suite_running(suite)
        low = suite.verb('param', 'set', '/heading_autopilot', 'delta_max', '0.001')
        assert low.returncode == 1 and 'locked' in low.stderr, (low.stdout, low.stderr)
        off = suite.verb('lifecycle', 'set', '/heading_autopilot', 'deactivate')
        assert off.returncode == 1, (off.stdout, off.stderr)
        assert suite.verb('lifecycle', 'get', '/heading_autopilot').stdout == 'active [3]\n'
        pause = suite.verb('service', 'call', '/vf_guidance/pause', 'std_srvs/srv/Trigger')
        assert 'success=False' in pause.stdout and 'locked' in pause.stdout, pause.stdout
        got = suite.verb('param', 'get', '/heading_autopilot', 'delta_max')
        assert got.stdout == 'Double value is: %r\n' % load_config(
            'paper_straight').autopilot.delta_max, got.stderr
    finally:
        suite.close()
    assert 'changed from outside' not in suite.err, suite.err


def _live_view_port(log_path, proc):
    """Wait for the live view to say where it listens (evidence); return the port."""
    end = time.monotonic() + HANG
    while True:
        try:
            with open(log_path, encoding='utf-8') as f:
                found = re.search(r'Foxglove WebSocket server on ws://127\.0\.0\.1:(\d+)',
                                  f.read())
        except FileNotFoundError:
            found = None
        if found:
            return int(found.group(1))
        assert proc.poll() is None, 'run_mission ended before the live view listened'
        assert time.monotonic() < end, 'the live view never listened'
        time.sleep(0.2)


async def _foxglove_client(port, n_odom, deadline):
    """Connect on foxglove.sdk.v1; return (negotiated subprotocol, channels, /odom, times)."""
    import websockets
    # The server is listening (its log said so on that port): one connection attempt.
    ws = await websockets.connect('ws://127.0.0.1:%d' % port, max_size=None,
                                  subprotocols=['foxglove.sdk.v1'],
                                  open_timeout=deadline - time.monotonic())
    channels, odom, times = {}, [], []
    subscribed = False
    async with ws:
        while len(odom) < n_odom or not times:
            try:
                raw = await asyncio.wait_for(ws.recv(), timeout=deadline - time.monotonic())
            except websockets.exceptions.ConnectionClosed as exc:
                raise AssertionError('closed by live_view (%s) after %d /odom, %d times, '
                                     'channels %s' % (exc, len(odom), len(times),
                                                      sorted(channels))) from exc
            if isinstance(raw, str):
                msg = json.loads(raw)
                if msg.get('op') == 'advertise':
                    channels.update({ch['topic']: ch for ch in msg['channels']})
                if not subscribed and '/odom' in channels:
                    subscribed = True
                    await ws.send(json.dumps({'op': 'subscribe', 'subscriptions': [
                        {'id': 1, 'channelId': channels['/odom']['id']}]}))
            elif raw[0] == 1:                       # message data
                _sub, log_ns = struct.unpack_from('<IQ', raw, 1)
                odom.append((log_ns, bytes(raw[13:])))
            elif raw[0] == 2:                       # time
                times.append(struct.unpack_from('<Q', raw, 1)[0])
        return ws.subprotocol, channels, odom, times


def test_a_protocol_client_receives_odom_from_live_view_as_the_bag_has_it(tmp_path):
    from mcap.reader import make_reader
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message
    scenario = one_leg_scenario(str(tmp_path))      # 89 s of sim time, 18 s here
    bag = str(tmp_path / 'bag')
    logs = tmp_path / 'logs'
    # Port 0: the live view binds a free port itself and names it in its log. A port chosen
    # here and bound later by the live view could be taken in between (another mission's live
    # view on this shared machine, or this client's own retries connecting to themselves).
    proc = subprocess.Popen(mission_cmd(scenario, '--mode', 'realtime', '--real-time-factor',
                                        '5', '--live', '--live-port', '0', '--bag', bag,
                                        '--log-dir', str(logs)),
                            env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        try:
            port = _live_view_port(logs / 'live_view.log', proc)
            proto, channels, odom, times = asyncio.run(
                _foxglove_client(port, 20, time.monotonic() + HANG))
        except AssertionError as exc:
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
            out, err = proc.communicate(timeout=HANG)
            with open(logs / 'live_view.log', encoding='utf-8') as f:
                raise AssertionError('%s\nrun_mission: %s %s\nlive_view.log: %s'
                                     % (exc, out, err, f.read())) from exc
        stdout, stderr = proc.communicate(timeout=HANG)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, (stdout, stderr)
    # run_mission says where the live view listens, once it does.
    assert 'run_mission: live view on ws://127.0.0.1:%d' % port in stdout, stdout
    assert proto == 'foxglove.sdk.v1'
    mcap_file = sorted(f for f in os.listdir(bag) if f.endswith('.mcap'))[0]
    with open(os.path.join(bag, mcap_file), 'rb') as f:
        summary = make_reader(f).get_summary()
    # Every topic of the bag is advertised with the bag's schema (name, encoding, text).
    for ch in summary.channels.values():
        schema = summary.schemas[ch.schema_id]
        live = channels[ch.topic]
        assert (live['schemaName'], live['schemaEncoding'], live['encoding']) == (
            schema.name, schema.encoding, ch.message_encoding), ch.topic
        assert live['schema'] == schema.data.decode(), ch.topic
    recorded = {log_ns: data for topic, log_ns, data in read_bag(bag).messages
                if topic == '/odom'}
    for log_ns, data in odom:
        msg = deserialize_message(data, Odometry)
        stamp = msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec
        assert log_ns == stamp                      # logged at sim time
        assert recorded[stamp] == data              # the bag's message, byte for byte
        assert msg.header.frame_id == 'map'
    assert set(times) <= set(recorded) | {0}       # the server's time is sim time
    assert max(times) > 0
