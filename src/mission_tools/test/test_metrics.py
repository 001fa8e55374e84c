"""Metrics of a synthetic time series whose values were computed by hand."""

import math

import numpy as np
import pytest

from mission_tools.metrics import compute_metrics

N = 10
SYNTH = {
    't': np.arange(N, dtype=float),
    'y_e': np.array([4.0, 3.0, 0.5, -0.5, 0.3, 1.5, 0.2, 0.1, 0.0, 0.0]),
    'leg': np.array([0, 0, 0, 0, 0, 1, 1, 1, 1, 1], dtype=float),
    'delta': np.array([0.1, 0.1, -0.2, 0, 0, 0, 0, 0, 0, 0], dtype=float),
    'delta_c': np.array([0.7, 0.7, 0, 0, 0, 0, 0, 0, 0, 0], dtype=float),
    'psi': np.full(N, math.pi - 0.1),
    'psi_d': np.full(N, -math.pi + 0.1),
    'u': np.ones(N),
    'v': np.ones(N),
    'complete': True,
}


def test_metrics_by_hand():
    m = compute_metrics(SYNTH)
    assert m['complete'] and m['time_to_complete_s'] == 9.0
    # sqrt(27.89 / 10)
    assert m['cte_rms_m'] == pytest.approx(1.670030, abs=1e-6)
    assert m['cte_max_m'] == 4.0
    # First |y_e| <= 1 m at t = 2 s; then sqrt(2.89 / 8), max 1.5.
    assert m['approach_time_s'] == 2.0
    assert m['cte_rms_after_approach_m'] == pytest.approx(0.601041, abs=1e-6)
    assert m['cte_max_after_approach_m'] == 1.5
    assert m['cte_rms_per_leg_m']['0'] == pytest.approx(math.sqrt(25.59 / 5))
    assert m['cte_rms_per_leg_m']['1'] == pytest.approx(math.sqrt(2.30 / 5))
    # Leg 1 starts at t = 5 with |y_e| = 1.5 > 1, inside the band from t = 6.
    assert m['settling_after_switch_s'] == {'1': 1.0}
    # wrap(psi - psi_d) = -0.2 rad everywhere.
    assert m['heading_error_rms_deg'] == pytest.approx(math.degrees(0.2))
    assert m['rudder_mean_abs_deg'] == pytest.approx(math.degrees(0.04))
    assert m['rudder_rate_mean_abs_deg_s'] == pytest.approx(math.degrees(0.5 / 9))
    assert m['rudder_saturated_share'] == pytest.approx(0.2)
    assert m['crab_angle_mean_abs_deg'] == pytest.approx(45.0)
    assert m['speed_over_ground_mean_m_s'] == pytest.approx(math.sqrt(2.0))


def test_unfinished_mission_has_no_completion_time():
    m = compute_metrics(dict(SYNTH, complete=False))
    assert math.isnan(m['time_to_complete_s'])


def test_settling_that_never_happens_is_nan():
    data = dict(SYNTH, y_e=np.array([4.0, 3.0, 0.5, -0.5, 0.3, 1.5, 2.0, 2.0, 2.0, 2.0]))
    assert math.isnan(compute_metrics(data)['settling_after_switch_s']['1'])


def test_heading_loops_count_full_turns_per_leg():
    from mission_tools.metrics import heading_loops
    # Leg 0: two full turns to starboard in 10 deg steps (720 deg, wrapped samples); leg 1:
    # a 350 deg swing to port and back (no loop); leg 2: 1.5 turns to port (1 loop).
    p0 = np.radians(np.arange(0.0, 721.0, 10.0))
    p1 = np.radians(np.concatenate((np.arange(0.0, -351.0, -10.0), np.arange(-340.0, 1.0, 10.0))))
    p2 = np.radians(np.arange(0.0, -541.0, -10.0))
    psi = np.concatenate((p0, p1, p2))
    leg = np.concatenate((np.zeros(len(p0)), np.ones(len(p1)), np.full(len(p2), 2.0)))
    from ship_common.angles import wrap_to_pi
    assert heading_loops(wrap_to_pi(psi), leg) == {'0': 2, '1': 0, '2': 1}
    m = compute_metrics({'t': np.arange(len(psi), dtype=float), 'y_e': np.zeros(len(psi)),
                         'leg': leg, 'delta': np.zeros(len(psi)), 'psi': wrap_to_pi(psi)})
    assert m['heading_loops'] == 3 and m['heading_loops_per_leg']['1'] == 0
    assert compute_metrics(SYNTH)['heading_loops'] == 0
