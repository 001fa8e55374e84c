"""
System tests over DDS (real processes): the suite in realtime mode, and a mission that fails.

``run_mission --mode realtime --real-time-factor 10`` on ``short_two_legs`` (two 30 m legs,
156 s of sim time): the sim steps on a wall-clock timer with the latest command, as on a ship,
recorded to a bag. And ``paper_literal_current`` in lockstep: run_mission must stop it at the
waypoint manager's feasibility verdict with exit 1 and the reason.
"""

import math
import os
import subprocess
import time

import numpy as np
import pytest
import yaml

from ship_lab.replay import load_series
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config
from waypoint_manager.path import leg_end_rule

ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')


def run_mission(*args, timeout=120):
    t0 = time.monotonic()
    proc = subprocess.run(['ros2', 'run', 'ship_bringup', 'run_mission', '--quiet', *args],
                          env=ENV, capture_output=True, text=True, timeout=timeout)
    return proc, time.monotonic() - t0


def test_whole_suite_in_realtime_at_10x_to_completion_with_the_bag(tmp_path):
    bag = str(tmp_path / 'rt')
    proc, wall = run_mission('--scenario', 'short_two_legs', '--mode', 'realtime',
                             '--real-time-factor', '10', '--bag', bag)
    print(proc.stdout, proc.stderr)
    assert proc.returncode == 0, proc.stderr
    assert 'mission complete' in proc.stdout
    with open(os.path.join(bag, 'metadata.yaml')) as f:
        meta = yaml.safe_load(f)['rosbag2_bagfile_information']
    counts = {t['topic_metadata']['name']: t['message_count']
              for t in meta['topics_with_message_count']}
    ts = load_series(bag).series
    ref = run_batch(load_config('short_two_legs'))
    # Measured: 156.3 s sim in both (1564 states). In realtime the sim steps with the latest
    # command, whether or not it answers the state (how many do depends on the machine's load:
    # 1546 of 1564 at 10x on an idle machine), so the run agrees with the lockstep one closely
    # but not to the bit, and the counts are checked for what holds under any load.
    assert ts.complete and ref.complete
    assert ts.end_time == pytest.approx(ref.end_time, rel=0.25)
    # Every state of the series is an /odom of the bag (the bag may hold more: the initial
    # state repeated for late joiners, the states stepped before the halt).
    assert counts['/odom'] >= len(ts)
    # Commands and estimates were recorded (how many answer a state depends on the load; a
    # stale input makes the autopilot send amidships commands of its own besides).
    assert counts['/rudder_cmd'] > 0 and counts['/current_estimate'] > 0
    print('commands in time: %d of %d states' % (counts['/rudder_cmd'], counts['/odom']))
    assert counts['/mission_failed'] == 1
    # Completed by the leg-end rule at the last state (the circle, or passed the end on the path).
    wp = load_config('short_two_legs').waypoints
    (ex, ey), (px, py) = wp.waypoints()[-1], wp.waypoints()[-2]
    ux, uy = (ex - px) / math.hypot(ex - px, ey - py), (ey - py) / math.hypot(ex - px, ey - py)
    rule, _ = leg_end_rule(ts['x'][-1] - ex, ts['y'][-1] - ey, ux, uy, wp.acceptance_radius,
                           wp.completion_cross_track_bound)
    assert rule in ('circle', 'passed'), rule
    # The last recorded cross-track error: in realtime the mission may end before the guidance
    # answers the final state (its y_e is then missing, NaN; seen once in a clean-clone CI run).
    y_e = ts['y_e'][np.isfinite(ts['y_e'])]
    assert len(y_e) > 0
    assert abs(y_e[-1]) < 1.0


def test_run_mission_stops_an_infeasible_mission_promptly_with_the_reason():
    proc, wall = run_mission('--scenario', 'paper_literal_current', '--no-bag')
    assert proc.returncode == 1, (proc.stdout, proc.stderr)
    line = [s for s in proc.stderr.splitlines() if 'mission failed' in s][-1]
    # The worst remaining leg: the one nearest upstream (leg 6, -1.4 deg).
    assert 'infeasible leg 6 (359 deg): along-track speed over ground 0.01' in line
    assert '< minimum progress 0.050 m/s (estimated current 0.40 m/s toward 180 deg' in line
    t_sim = float(line.split('t = ')[1].split(' s')[0])
    # The verdict comes at the settle time (50 s) plus the confirmation (20 s); the sim halts on
    # it (/mission_failed), a few states later at most on a loaded machine: well before the
    # mission's time limit, which would be the other way to end.
    limit = load_config('paper_literal_current').mission.time_limit
    assert 70.0 <= t_sim < limit
