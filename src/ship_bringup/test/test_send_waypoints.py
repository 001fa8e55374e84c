"""send_waypoints: its input rules, delivery to a waypoint manager and its verdict (exit codes)."""

import os
import re
import subprocess
import sys
import threading
import time

import pytest
from diagnostic_msgs.msg import DiagnosticStatus
from nav_msgs.msg import Path
from rclpy.parameter import Parameter

from ship_bringup.send_waypoints import InputError, main, parse_waypoints
from ship_ros.node_support import LATCHED
from ship_testing.node_harness import RosHarness
from waypoint_manager.node import WaypointManagerNode


def test_enu_pairs_are_default_and_ned_pairs_with_the_flag(tmp_path):
    assert parse_waypoints(['5', '10', '5', '40'])[0] == [(10.0, 5.0), (40.0, 5.0)]
    assert parse_waypoints(['--ned', '10', '5', '40', '5'])[0] == [(10.0, 5.0), (40.0, 5.0)]
    f = tmp_path / 'wp.yaml'
    f.write_text('waypoints_enu: [[5, 10], [5, 40]]\n')
    assert parse_waypoints(['--file', str(f)])[0] == [(10.0, 5.0), (40.0, 5.0)]
    # A scenario file: its waypoint manager's waypoints_ned.
    scen = os.path.join(os.path.dirname(__file__), '..', '..', '..', 'config', 'scenarios',
                        'short_two_legs.yaml')
    if os.path.isfile(scen):
        assert parse_waypoints(['--file', scen])[0] == [(10.0, 5.0), (40.0, 5.0), (70.0, 5.0)]


@pytest.mark.parametrize('argv, reason', [
    (['1', '2', '3'], 'odd number of values (3)'),
    (['1', '2'], 'at least two waypoints'),
    (['0', '0', '0', '0', '5', '5'], 'waypoints 1 and 2 are equal'),
    (['0', '0', 'nan', '5'], 'finite'),
    (['0', '0', 'x', '5'], 'numbers expected'),
])
def test_bad_input_is_one_line_and_exit_2(argv, reason, capsys):
    with pytest.raises(InputError, match=re.escape(reason)):
        parse_waypoints(argv)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count('\n') == 1 and err.startswith('send_waypoints: ') and reason in err


def test_delivered_to_the_waypoint_manager_and_exit_0():
    with RosHarness(WaypointManagerNode) as h:
        paths = h.listen(Path, '/path', LATCHED)
        env = dict(os.environ, ROS_DOMAIN_ID=str(h.context.get_domain_id()),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        proc = subprocess.Popen([sys.executable, '-m', 'ship_bringup.send_waypoints', '--ned',
                                 '10', '5', '40', '5', '70', '5'], env=env, text=True,
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE)
        end = time.monotonic() + 30.0
        while proc.poll() is None and time.monotonic() < end:
            h.spin_for(0.1)
        out, err = proc.communicate(timeout=5.0)
        assert proc.returncode == 0, err
        assert ('accepted by the waypoint manager: 3 waypoints (2 legs) on /waypoints in map'
                in out)
        assert h.spin_until(lambda: h.node.params.value.waypoints_ned
                            == (10.0, 5.0, 40.0, 5.0, 70.0, 5.0))
        assert h.spin_until(lambda: paths and len(paths[-1].poses) == 121)   # 60 m at 0.5


def test_no_subscriber_is_exit_1(capsys):
    env_domain = os.environ.get('ROS_DOMAIN_ID')
    os.environ['ROS_DOMAIN_ID'] = '231'
    try:
        assert main(['--timeout', '0.5', '0', '0', '0', '10']) == 1
    finally:
        if env_domain is None:
            del os.environ['ROS_DOMAIN_ID']
        else:
            os.environ['ROS_DOMAIN_ID'] = env_domain
    assert 'no subscriber on /waypoints within' in capsys.readouterr().err


def _run_beside(h, argv, capsys):
    """Run send_waypoints.main(argv) here while the harness spins in a thread; (rc, out, err)."""
    stop = threading.Event()

    def spin():
        while not stop.is_set():
            h.executor.spin_once(timeout_sec=0.02)
    spinner = threading.Thread(target=spin)
    spinner.start()
    old = os.environ.get('ROS_DOMAIN_ID')
    os.environ['ROS_DOMAIN_ID'] = str(h.context.get_domain_id())
    try:
        t0 = time.monotonic()
        rc = main(argv)
        took = time.monotonic() - t0
    finally:
        stop.set()
        spinner.join()
        if old is None:
            del os.environ['ROS_DOMAIN_ID']
        else:
            os.environ['ROS_DOMAIN_ID'] = old
    out, err = capsys.readouterr()
    print('send_waypoints %s: exit %d in %.2f s: %s'
          % (' '.join(argv), rc, took, (out + err).strip()))
    return rc, out, err


def test_a_leg_shorter_than_the_managers_r_is_refused_with_its_r(capsys):
    """send_waypoints 5 10 5 13: a 3 m leg, R = 6.5 m on the manager: exit 2, not 'sent'."""
    with RosHarness(WaypointManagerNode) as h:
        rc, out, err = _run_beside(h, ['--timeout', '60', '5', '10', '5', '13'], capsys)
    assert rc == 2 and not out
    why = 'leg 1 (waypoint 1 to 2) is 3 m long, shorter than the circle of acceptance R = 6.5'
    assert why in err and err.count('\n') == 1


def test_the_same_leg_is_accepted_by_a_manager_with_a_smaller_r(capsys):
    """The manager's own R (2 m), read from its parameters: the 3 m leg is accepted, exit 0."""
    with RosHarness(WaypointManagerNode, [Parameter('acceptance_radius', value=2.0)]) as h:
        rc, out, err = _run_beside(h, ['--timeout', '60', '5', '10', '5', '13'], capsys)
        assert rc == 0, err
        assert 'accepted by the waypoint manager: 2 waypoints (1 legs)' in out
        assert h.node.params.value.waypoints_ned == (10.0, 5.0, 13.0, 5.0)


def test_refused_by_the_manager_is_exit_3_with_its_reason(capsys):
    """A frame the manager does not take: it refuses on /waypoints_verdict; exit 3, its reason."""
    with RosHarness(WaypointManagerNode) as h:
        before = h.node.params.value.waypoints_ned
        rc, out, err = _run_beside(h, ['--timeout', '60', '--frame-id', 'odom', '0', '0', '0',
                                       '50'], capsys)
        assert h.node.params.value.waypoints_ned == before
    assert rc == 3 and not out
    assert "refused: frame_id is 'odom', expected 'map'" in err


def test_more_waypoints_than_max_waypoints_is_refused_before_sending(capsys):
    with RosHarness(WaypointManagerNode, [Parameter('max_waypoints', value=7)]) as h:
        argv = ['--timeout', '60'] + [str(v) for k in range(8) for v in (0, 10 * k)]
        rc, out, err = _run_beside(h, argv, capsys)
    assert rc == 2 and 'at most 7 waypoints (max_waypoints), got 8' in err


def test_a_namespaced_manager_gets_them_and_its_verdict_comes_back(capsys):
    """--namespace vessel2: /vessel2/waypoints, the verdict on /vessel2/waypoints_verdict."""
    def manager(**kwargs):
        return WaypointManagerNode(namespace='/vessel2', **kwargs)
    with RosHarness(manager) as h:
        verdicts = h.listen(DiagnosticStatus, '/vessel2/waypoints_verdict', LATCHED)
        rc, out, err = _run_beside(h, ['--timeout', '60', '--namespace', 'vessel2', '--ned',
                                       '10', '5', '40', '5'], capsys)
        assert rc == 0, err
        assert ('accepted by the waypoint manager: 2 waypoints (1 legs) on /vessel2/waypoints '
                'in map' in out)
        assert h.node.params.value.waypoints_ned == (10.0, 5.0, 40.0, 5.0)
        assert h.spin_until(lambda: verdicts and verdicts[-1].level == DiagnosticStatus.OK)


def test_geodetic_pairs_about_a_datum_or_a_scenario_datum(tmp_path):
    from ship_common.geodesy import Datum, waypoints_to_geodetic
    from ship_mission.suite_config import load_config
    d = Datum(53.5615, 10.005, 0.0)
    geo = waypoints_to_geodetic([10.0, 5.0, 40.0, 5.0], d)
    args = ['--geodetic'] + ['%.12f' % v for v in geo]

    def flat(argv):
        return [c for p in parse_waypoints(argv)[0] for c in p]
    want = pytest.approx([10.0, 5.0, 40.0, 5.0], abs=1e-6)
    assert flat(args + ['--datum', '53.5615,10.005']) == want
    # The scenario's datum: paper_straight_geodetic's is the same point.
    assert flat(args + ['--scenario', 'paper_straight_geodetic']) == want
    f = tmp_path / 'wp.yaml'
    f.write_text('datum_lat_deg: 53.5615\ndatum_lon_deg: 10.005\nwaypoints_geodetic: [%s]\n'
                 % ', '.join('%.12f' % v for v in geo))
    assert flat(['--file', str(f)]) == want
    # A geodetic scenario file: its waypoints as it loads.
    cfg = load_config('paper_straight_geodetic')
    assert flat(['--file', cfg.path]) == list(cfg.waypoints.waypoints_ned)


@pytest.mark.parametrize('argv, reason', [
    (['--geodetic', '53.56', '10.0', '53.57', '10.0'], 'need a datum'),
    (['--geodetic', '--scenario', 'paper_straight', '53.56', '10.0', '53.57', '10.0'],
     'need a datum'),
    (['--geodetic', '--datum', '53.5,10', '91', '10.0', '53.57', '10.0'], 'latitude'),
    (['--geodetic', '--ned', '--datum', '53.5,10', '53.56', '10.0', '53.57', '10.0'],
     'not both'),
])
def test_bad_geodetic_input_is_refused_before_sending(argv, reason):
    with pytest.raises(InputError, match=reason):
        parse_waypoints(argv)


def test_a_bad_datum_is_a_usage_error(capsys):
    with pytest.raises(SystemExit):
        parse_waypoints(['--geodetic', '--datum', '95,10', '1', '2', '3', '4'])
    assert 'datum_lat_deg' in capsys.readouterr().err
