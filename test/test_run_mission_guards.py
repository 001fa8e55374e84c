"""
run_mission's guards with real processes (issue 10): short runs, no bag.

A second /clock publisher on the mission's domain stops it; an integer and a YAML 1.1 string
float in the scenario reach the nodes as floats, and the sim-time limit then ends the run;
Ctrl-C gives 130. Every process runs with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST.
"""

import contextlib
import os
import re
import signal
import subprocess
import time

import psutil
import rclpy
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock

from ship_mission.suite_config import load_config

ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
CMD = ['ros2', 'run', 'ship_bringup', 'run_mission', '--no-bag', '--quiet']


@contextlib.contextmanager
def _mission(*args):
    """Start run_mission; kill it at the end if it still runs (children follow, PDEATHSIG)."""
    proc = subprocess.Popen(CMD + list(args), env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    try:
        yield proc
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()


def _domain(proc):
    line = proc.stdout.readline()
    match = re.search(r'ROS_DOMAIN_ID=(\d+)', line)
    assert match, line
    return int(match.group(1))


def test_a_second_clock_publisher_stops_the_mission_with_the_reason():
    with _mission('--scenario', 'paper_straight') as proc:
        dom = _domain(proc)
        ctx = rclpy.Context()
        rclpy.init(args=[], context=ctx, domain_id=dom,
                   signal_handler_options=SignalHandlerOptions.NO)
        intruder = Node('intruder', context=ctx)
        try:
            time.sleep(3.0)                        # the mission is running
            intruder.create_publisher(Clock, '/clock', 10)
            # A generous deadline that only a hang reaches: the check runs every 0.5 s.
            out, err = proc.communicate(timeout=120)
        finally:
            intruder.destroy_node()
            rclpy.try_shutdown(context=ctx)
    assert proc.returncode == 1, (out, err)
    assert ('/clock has 2 publishers: another mission or node publishes on ROS_DOMAIN_ID %d'
            % dom) in err
    assert 'mission complete' not in out       # found and stopped before the end


def test_integers_reach_the_nodes_as_floats_and_the_time_limit_ends_the_run(tmp_path):
    with open(load_config('paper_straight').path) as f:
        text = f.read()
    scenario = tmp_path / 'ints.yaml'
    # delta: 6 was refused by the node (rclpy types it INTEGER); 1.5e3 was read as a string
    scenario.write_text(text.replace('delta: 6.5 ', 'delta: 6 ')
                        .replace('time_limit: 1500.0', 'time_limit: 1.5e3'))
    assert 'delta: 6 ' in scenario.read_text()
    proc = subprocess.run(CMD + ['--scenario', str(scenario), '--time-limit', '5',
                                 '--log-dir', str(tmp_path / 'logs')],
                          env=ENV, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 1, (proc.stdout, proc.stderr)
    assert proc.stderr.strip() == 'run_mission: sim-time limit 5 s reached before completion'
    with open(tmp_path / 'logs' / 'params.yaml') as f:
        assert re.search(r'^    delta: 6\.0$', f.read(), re.M)


def test_ctrl_c_stops_everything_with_130():
    with _mission('--scenario', 'paper_straight') as proc:
        _domain(proc)     # printed once every child has been started
        family = psutil.Process(proc.pid).children(recursive=True)
        assert len(family) >= 4
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, (out, err)
    assert 'SIGINT: stopping' in err
    gone, alive = psutil.wait_procs(family, timeout=10)
    assert not alive, [p.cmdline() for p in alive]
