"""
System test of issue 19: noisy sensors and waves through the ROS suite equal the in-process runner.

paper_straight_sea over its first four waypoints (two leg switches) runs through run_mission
with a bag; the same scenario and seed through run_batch must give the same true track, the
same measurements and the same commands to 1e-9 (the ENU/quaternion round trip of the
messages is the only difference), the bag's /odom must carry the sensor model's covariances,
and the bag's scenario record the seed and the sensor settings.
"""

import json
import math
import os
import subprocess

import numpy as np
import pytest

from ship_bags.bag_reader import read_bag
from ship_lab.replay import load_series
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config

ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
PAPER_WAYPOINTS = ('waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0, 200.0, 22.0, 280.0, '
                   '5.0, 360.0, 20.0, 440.0, 18.0]')
COLUMNS = ('x', 'y', 'psi', 'u', 'v', 'r', 'x_m', 'y_m', 'psi_m', 'u_m', 'v_m', 'r_m',
           'delta', 'delta_c', 'y_e', 'y_e_true', 'psi_d')


@pytest.fixture(scope='module')
def sea_mission(tmp_path_factory):
    base = tmp_path_factory.mktemp('sea')
    with open(load_config('paper_straight_sea').path, encoding='utf-8') as f:
        text = f.read()
    assert text.count(PAPER_WAYPOINTS) == 1
    text = text.replace(PAPER_WAYPOINTS,
                        'waypoints_ned: [40.0, 20.0, 120.0, 25.0, 160.0, 18.0, 200.0, 22.0]')
    scenario = str(base / 'paper_straight_sea_3legs.yaml')
    with open(scenario, 'w', encoding='utf-8') as f:
        f.write(text)
    bag = str(base / 'bag')
    proc = subprocess.run(['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario', scenario,
                           '--bag', bag, '--quiet'], env=ENV, capture_output=True, text=True,
                          timeout=900)
    return {'scenario': scenario, 'bag': bag, 'proc': proc}


def test_sea_mission_completes_over_dds(sea_mission):
    p = sea_mission['proc']
    assert p.returncode == 0, (p.stdout, p.stderr)
    assert 'mission complete' in p.stdout


def test_ros_suite_with_noise_and_waves_equals_the_in_process_runner(sea_mission):
    ros = load_series(sea_mission['bag']).series
    cfg = load_config(sea_mission['scenario'])
    assert cfg.sensors.seed == 19 and cfg.sensors.sensor_noise and cfg.waves.active
    ref = run_batch(cfg)
    assert ref.complete and ros.complete
    assert len(ros) == len(ref)
    assert ref['leg'][-1] >= 2
    # The noise is there: the measurement differs from the truth (by far more than 1e-9).
    assert np.max(np.abs(ref['psi_m'] - ref['psi'])) > 1e-4
    for col in COLUMNS:
        assert np.max(np.abs(ros[col] - ref[col])) < 1e-9, col


def test_odom_carries_the_sensor_model_covariances(sea_mission):
    cfg = load_config(sea_mission['scenario'])
    s = cfg.sensors
    # Hand-derived: white^2 + bias^2 (a fix of this step; a held fix adds (age U)^2).
    pos = s.gnss_position_std ** 2 + s.gnss_position_bias_std ** 2
    yaw = math.radians(s.compass_std_deg) ** 2 + math.radians(s.compass_bias_std_deg) ** 2
    vel = s.gnss_velocity_std ** 2
    rate = math.radians(s.gyro_rate_std_deg_s) ** 2 + math.radians(s.gyro_bias_std_deg_s) ** 2
    bag = read_bag(sea_mission['bag'], lambda have: {'/odom'})
    fresh = held = 0
    for _, msg in bag.decode('/odom'):
        pc, tc = msg.pose.covariance, msg.twist.covariance
        assert pc[35] == pytest.approx(yaw, rel=1e-12)
        assert tc[0] == tc[7] == pytest.approx(vel, rel=1e-12)
        assert tc[35] == pytest.approx(rate, rel=1e-12)
        assert pc[0] == pc[7]
        if pc[0] == pytest.approx(pos, rel=1e-12):
            fresh += 1
        else:
            assert pc[0] > pos
            held += 1
    assert fresh > 1000 and held > 0      # dropouts at 2 % and outages: some fixes are held


def test_bag_records_the_seed_and_the_sensor_settings(sea_mission):
    bag = read_bag(sea_mission['bag'], lambda have: set())
    assert bag.scenario['seed'] == '19'
    sensors = json.loads(bag.scenario['sensors'])
    assert sensors['seed'] == 19 and sensors['sensor_noise'] is True
    assert sensors['sensor_delay'] == 0.1
    waves = json.loads(bag.scenario['waves'])
    assert waves['wave_yaw_rms_deg'] == 0.2
