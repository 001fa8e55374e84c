"""A synthetic bag with known signals: its time series and metrics equal hand values."""

import json
import math

import pytest
from nav_msgs.msg import Odometry
from rclpy.serialization import serialize_message
from std_msgs.msg import Bool, Float64

from ship_lab.replay import load_series
from ship_bags.bag_writer import BagWriter, qos_dict
from ship_ros.ros_conversions import fill_odometry, heading_to_topic
from ship_lab import analyze_bag
from ship_mission.metrics import compute_metrics

SCENARIO = """/**:
  ros__parameters: {use_sim_time: true}
ship_sim:
  ros__parameters: {current_speed: 0.0}
waypoint_manager:
  ros__parameters:
    waypoints_ned: [0.0, 0.0, 100.0, 0.0]
    acceptance_radius: 5.0
"""


def _write(folder, steps):
    """Write ``steps`` states at 10 Hz: north at 1 m/s, 2 m east of the leg, rudder 0.1 rad."""
    w = BagWriter(folder, {}, {'scenario_name': 'synthetic', 'scenario_yaml': SCENARIO})
    q = [qos_dict('reliable', 'volatile', 10)]
    for topic, ty in (('/odom', 'nav_msgs/msg/Odometry'), ('/rudder_cmd', 'std_msgs/msg/Float64'),
                      ('/rudder_angle', 'std_msgs/msg/Float64'),
                      ('/cross_track_error', 'std_msgs/msg/Float64'),
                      ('/heading_ref', 'std_msgs/msg/Float64'),
                      ('/mission_complete', 'std_msgs/msg/Bool')):
        w.add_topic(topic, ty, q)
    for k in range(steps):
        ns = k * 100_000_000
        w.write('/odom', ns, serialize_message(fill_odometry(Odometry(), ns, 0.1 * k, 2.0, 0.0,
                                                             1.0, 0.0, 0.0)))
        for topic, value in (('/rudder_cmd', 0.1), ('/rudder_angle', 0.1),
                             ('/cross_track_error', 2.0),
                             ('/heading_ref', heading_to_topic(0.05))):
            w.write(topic, ns, serialize_message(Float64(data=value)))
    w.write('/mission_complete', (steps - 1) * 100_000_000, serialize_message(Bool(data=True)))
    w.close()


def test_a_one_state_bag_prints_why_instead_of_a_rate(tmp_path, capsys):
    # One state, 2 m off the path: no rudder rate (needs two samples) and no approach; the
    # rest is computed from the one sample. analyze_bag still exits 0 (a bag that serves).
    _write(str(tmp_path / 'one'), 1)
    out = tmp_path / 'm.json'
    assert analyze_bag.main([str(tmp_path / 'one'), '--json', str(out)]) == 0
    text = capsys.readouterr().out
    lines = {ln.split(None, 1)[0]: ln.split(None, 1)[1] for ln in text.splitlines()
             if ln.startswith('  ')}
    assert lines['rudder_rate_mean_abs_deg_s'] == 'missing: needs at least 2 samples (have 1)'
    assert lines['approach_time_s'] == 'missing: never within 1 m of the path'
    assert lines['samples'] == '1' and lines['rudder_saturated_share'] == '0'
    assert lines['cte_rms_m'] == '2' and lines['time_to_complete_s'] == '0'
    assert 'nan' not in text
    m = json.loads(out.read_text())['synthetic']
    assert m['missing']['rudder_rate_mean_abs_deg_s'] == 'needs at least 2 samples (have 1)'
    assert 'rudder_rate_mean_abs_deg_s' not in m and m['rudder_mean_abs_deg'] == pytest.approx(
        math.degrees(0.1))


def test_synthetic_bag_metrics_by_hand(tmp_path):
    # 10 s at 10 Hz: the ship runs north at 1 m/s, 2 m east of a northbound leg (y_e = +2 m),
    # heading 0 while the guidance asks 0.05 rad; rudder 0.1 rad commanded and held.
    _write(str(tmp_path / 'b'), 101)
    bs = load_series(str(tmp_path / 'b'))
    d = bs.series.data
    assert len(bs.series) == 101 and bs.series.complete
    assert d['x'][10] == pytest.approx(1.0) and d['y'][10] == pytest.approx(2.0)
    assert d['psi_d'][0] == pytest.approx(0.05)
    m = compute_metrics(bs.series)
    assert m['time_to_complete_s'] == pytest.approx(10.0)
    assert m['cte_rms_m'] == pytest.approx(2.0) and m['cte_max_m'] == pytest.approx(2.0)
    assert 'cte_rms_after_approach_m' not in m                # never within 1 m
    assert m['missing']['cte_rms_after_approach_m'] == 'never within 1 m of the path'
    assert m['heading_error_rms_deg'] == pytest.approx(math.degrees(0.05))
    assert m['rudder_mean_abs_deg'] == pytest.approx(math.degrees(0.1))
    assert m['rudder_rate_mean_abs_deg_s'] == pytest.approx(0.0)
    assert m['rudder_saturated_share'] == 0.0
    assert m['speed_over_ground_mean_m_s'] == pytest.approx(1.0)
    assert m['surge_through_water_mean_m_s'] == pytest.approx(1.0)
    assert m['crab_angle_max_abs_deg'] == pytest.approx(0.0)
    assert set(m['cte_rms_per_leg_m']) == {'0'}
