"""
The MMG plant over DDS: a lockstep mission with ``model_variant: mmg`` (issue 18).

paper_curved over its first three segments (as test_system's curved mission) with the sim
node running the MMG plant; the bag must equal the in-process runner on the same scenario to
1e-9, as the Abkowitz plant's missions do.
"""

import os
import subprocess

import numpy as np

from ship_bags.bag_reader import read_bag
from ship_lab.replay import load_series
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config

ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
PAPER_WAYPOINTS = ('waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0, 200.0, 22.0, 280.0, '
                   '5.0, 360.0, 20.0, 440.0, 18.0]')


def mmg_scenario(folder):
    """
    paper_curved through its first four waypoints, on the MMG plant.

    Measured in-process: complete at 269.2 s (2693 states) after two leg switches.
    """
    with open(load_config('paper_curved').path) as f:
        text = f.read()
    for old, new in ((PAPER_WAYPOINTS,
                      'waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0, 200.0, 22.0]'),
                     ('model_variant: literal', 'model_variant: mmg')):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = os.path.join(folder, 'paper_curved_3legs_mmg.yaml')
    with open(path, 'w') as f:
        f.write(text)
    return path


def test_the_mmg_plant_runs_through_the_suite_as_in_process(tmp_path):
    scenario = mmg_scenario(str(tmp_path))
    bag = str(tmp_path / 'mmg')
    proc = subprocess.run(['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario', scenario,
                           '--bag', bag, '--quiet'], env=ENV, capture_output=True, text=True,
                          timeout=600)
    assert proc.returncode == 0, (proc.stdout, proc.stderr)
    assert 'mission complete' in proc.stdout
    assert read_bag(bag).scenario['model_variant'] == 'mmg'
    ros = load_series(bag).series
    ref = run_batch(load_config(scenario))
    assert ref.complete and ros.complete and len(ros) == len(ref)
    assert ref['leg'][-1] >= 2
    for col in ('x', 'y', 'psi', 'r', 'delta', 'delta_c', 'y_e', 'psi_d'):
        assert np.max(np.abs(ros[col] - ref[col])) < 1e-9, col
