"""send_waypoints: its input rules, and delivery to a waypoint manager (in-process + a CLI)."""

import os
import re
import subprocess
import sys
import time

import pytest
from nav_msgs.msg import Path

from ship_bringup.send_waypoints import InputError, main, parse_waypoints
from ship_common.node_support import LATCHED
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
        assert 'sent 3 waypoints (2 legs) on /waypoints in map' in out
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
