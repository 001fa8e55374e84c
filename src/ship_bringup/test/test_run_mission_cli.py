"""run_mission before anything starts, and its guards (pure parts; issue 10)."""

import os

import pytest
import yaml

from ship_bringup import processes, run_mission
from ship_bringup.run_mission import (default_stall_timeout, default_wall_limit, Guard,
                                      output_dir_problem, parse_args, publisher_fault,
                                      UsageError)
from ship_common import domains
from ship_common.scenario import ScenarioError
from ship_mission.suite_config import load_config, write_params_file


@pytest.mark.parametrize('argv, match', [
    (['--time-limit', 'nan'], '^argument --time-limit: must be finite, got nan$'),  # ran for ever
    (['--time-limit', '-1'], r'^argument --time-limit: must be > 0, got -1$'),     # exited 1
    (['--time-limit', '2e6'], 'must be <= 1e[+]?0?6'),
    (['--domain-id', '233'], r'^argument --domain-id: must be <= 232, got 233$'),
    (['--domain-id', '-1'], 'must be >= 0'),
    (['--domain-id', '1.5'], 'must be a whole number'),
    (['--real-time-factor', '1001'], 'must be <= 1000'),   # ship_sim's own range
    (['--real-time-factor', '0'], 'must be > 0'),
    (['--real-time-factor', 'inf'], 'must be finite'),
    (['--wall-limit', 'nan'], 'must be finite'),
    (['--stall-timeout', '-3'], 'must be > 0'),
    (['--startup-timeout', 'x'], "must be a number, got 'x'"),
    (['--discovery-range', 'WAN'], 'invalid choice'),
    (['--bogus'], 'unrecognized arguments'),
])
def test_bad_command_line_values_are_one_line(argv, match):
    with pytest.raises(UsageError, match=match) as info:
        parse_args(argv)
    assert '\n' not in str(info.value)


def test_good_values_parse_and_discovery_defaults_to_localhost():
    args = parse_args(['--time-limit', '100', '--domain-id', '232', '--real-time-factor', '5'])
    assert (args.time_limit, args.domain_id, args.real_time_factor) == (100.0, 232, 5.0)
    assert args.discovery_range == 'LOCALHOST'


def _main(capsys, argv):
    status = run_mission.main(argv)
    return status, capsys.readouterr().err


def test_explicit_domain_id_takes_the_same_lock(capsys, tmp_path):
    dom = domains.claim_domain_id()          # as another run_mission would hold it
    status, err = _main(capsys, ['--domain-id', str(dom), '--no-bag',
                                 '--log-dir', str(tmp_path)])
    assert status == 2
    assert err == ('run_mission: ROS_DOMAIN_ID %d is in use by another mission on this machine '
                   '(%s is locked); give another --domain-id or leave it out\n'
                   % (dom, domains.domain_lock_path(dom)))


def test_scenario_typo_stops_run_mission_with_2(capsys, tmp_path):
    with open(load_config('paper_straight').path) as f:
        text = f.read()
    bad = tmp_path / 'typo.yaml'
    bad.write_text(text.replace('delta: 6.5 ', 'deltaa: 6.5 '))
    status, err = _main(capsys, ['--scenario', str(bad), '--no-bag'])
    assert status == 2 and 'vf_guidance.deltaa is not a parameter of vf_guidance' in err
    bad.write_text(text.replace('vf_guidance:', 'vf_guidanse:'))
    status, err = _main(capsys, ['--scenario', str(bad), '--no-bag'])
    assert status == 2 and "unknown section 'vf_guidanse'" in err
    assert err.count('\n') == 1


def test_unwritable_bag_and_log_folders_are_refused_before_start(capsys, tmp_path):
    blocker = tmp_path / 'a_file'
    blocker.write_text('')
    status, err = _main(capsys, ['--bag', str(blocker / 'bag'), '--log-dir', str(tmp_path)])
    assert status == 2 and err.startswith('run_mission: cannot write the bag: ')
    status, err = _main(capsys, ['--no-bag', '--log-dir', str(blocker / 'logs')])
    assert status == 2 and err.startswith('run_mission: cannot write the log folder: ')
    assert output_dir_problem(str(tmp_path / 'new' / 'dir')) is None


def test_in_process_runner_refuses_a_typo_too():
    with pytest.raises(ScenarioError, match='vf_guidance.deltaa'):
        load_config('paper_straight', {'vf_guidance': {'deltaa': 6.5}})


def test_params_file_for_the_nodes_has_floats_where_the_scenario_has_integers(tmp_path):
    cfg = load_config('paper_straight', {'vf_guidance': {'delta': 6},
                                         'ship_sim': {'lockstep_min_subscribers': 4.0}})
    path = write_params_file(cfg, str(tmp_path / 'params.yaml'))
    with open(path) as f:
        doc = yaml.safe_load(f)
    delta = doc['vf_guidance']['ros__parameters']['delta']
    subs = doc['ship_sim']['ros__parameters']['lockstep_min_subscribers']
    assert type(delta) is float and delta == 6.0 and type(subs) is int
    assert doc['mission']['ros__parameters']['time_limit'] == 1500.0


def test_guard_time_limit_wall_limit_and_stall():
    g = Guard(time_limit=100.0, wall_limit=50.0, stall_timeout=5.0)
    assert g.check(0.0, 0.0) is None
    assert g.check(0.0, 4.9) is None
    assert g.check(0.1, 9.0) is None                 # progress resets the stall clock
    assert g.check(0.1, 13.9) is None
    assert g.check(0.1, 14.2) == ('sim time has not advanced from t = 0.1 s for 5 s (wall): the '
                                  'suite is stalled')
    assert g.check(99.9, 15.0) is None
    assert g.check(100.0, 15.0) == 'sim-time limit 100 s reached before completion'
    assert Guard(0.25, 50.0, 5.0).check(0.3, 1.0) == ('sim-time limit 0.25 s reached before '
                                                      'completion')
    g = Guard(time_limit=100.0, wall_limit=50.0, stall_timeout=1e6)
    assert g.check(10.0, 50.5).startswith('wall-clock limit 50 s reached at t = 10.0 s (sim)')


def test_default_limits_follow_the_mode():
    # lockstep (35-44x real time here) is given real time; realtime 1.5 x its pace
    assert default_wall_limit(1500.0, 'lockstep', 1.0, 30.0) == 1560.0
    assert default_wall_limit(1500.0, 'realtime', 5.0, 30.0) == pytest.approx(30 + 450 + 30)
    assert default_stall_timeout('lockstep', 1.0, 0.1) == 30.0
    assert default_stall_timeout('realtime', 0.01, 0.1) == 100.0


def test_a_second_clock_or_odom_publisher_is_a_fault():
    assert publisher_fault({'/clock': 1, '/odom': 1}, 12) is None
    assert publisher_fault({'/clock': 0, '/odom': 0}, 12) is None
    assert publisher_fault({'/clock': 2, '/odom': 1}, 12) == (
        '/clock has 2 publishers: another mission or node publishes on ROS_DOMAIN_ID 12, and '
        'the two would mix')


def test_discovery_range_is_set_and_static_peers_pass_through(monkeypatch):
    monkeypatch.setenv('ROS_AUTOMATIC_DISCOVERY_RANGE', 'SUBNET')
    monkeypatch.setenv('ROS_STATIC_PEERS', '10.0.0.2')
    env = processes.local_dds_env(7, '/tmp', parse_args([]).discovery_range)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'     # run_mission's default
    assert env['ROS_STATIC_PEERS'] == '10.0.0.2' and env['ROS_DOMAIN_ID'] == '7'
    env = processes.local_dds_env(7, '/tmp', parse_args(['--discovery-range', 'SUBNET'])
                                  .discovery_range)
    assert env['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'SUBNET'  # the caller's untouched


def test_the_progress_line_shows_no_cross_track_error_until_one_is_known():
    from ship_bringup.monitor import progress_text
    assert progress_text(0.0, '-', float('nan')) == 't =     0.0 s   leg -       y_e =       - m'
    assert progress_text(12.5, '1/2', -3.25) == 't =    12.5 s   leg 1/2     y_e =   -3.25 m'


def test_the_live_views_address_is_read_from_its_log(tmp_path):
    log = tmp_path / 'live_view.log'
    assert run_mission.live_address(str(log)) is None           # not started yet
    log.write_text('[INFO] [live_view]: starting\n')
    assert run_mission.live_address(str(log)) is None           # not listening yet
    log.write_text('[INFO] [1.5] [live_view]: Foxglove WebSocket server on '
                   'ws://127.0.0.1:40123 (subprotocol foxglove.sdk.v1)\n')
    assert run_mission.live_address(str(log)) == 'ws://127.0.0.1:40123'
