"""run_batch with sensors and waves (ship_sim.sensors): seeded, bounded, off by default."""

import numpy as np
import pytest

from ship_common.params import ParameterError
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config


def test_a_delay_beyond_the_bound_is_refused():
    with pytest.raises(ParameterError, match='sensor_delay'):
        load_config('paper_straight', {'ship_sim': {'sensor_delay': 50.0}})


def test_a_run_is_reproducible_from_its_seed_and_the_seed_matters():
    ov = {'mission': {'time_limit': 60.0}}
    a = run_batch(load_config('paper_straight_sea', ov))
    b = run_batch(load_config('paper_straight_sea', ov))
    c = run_batch(load_config('paper_straight_sea', {**ov, 'ship_sim': {'seed': 20}}))
    for col in ('x', 'psi_m', 'delta_c'):
        assert np.array_equal(a[col], b[col]), col
    assert np.max(np.abs(a['psi_m'] - c['psi_m'])) > 1e-4
    assert a.meta['seed'] == 19


def test_without_sensors_and_waves_truth_and_measurement_are_one():
    ts = run_batch(load_config('paper_straight', {'mission': {'time_limit': 30.0}}))
    for m, t in (('x_m', 'x'), ('psi_m', 'psi'), ('u_m', 'u'), ('y_e_true', 'y_e')):
        assert np.array_equal(ts[m], ts[t])
