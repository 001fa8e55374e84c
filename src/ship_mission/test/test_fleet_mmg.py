"""The vectorised closed loop equals the scalar in-process runner on the MMG plant."""

import numpy as np
import pytest

from ship_mission import compiled_fleet
from ship_mission.closed_loop import run_batch
from ship_mission.fleet import run_fleet
from ship_mission.suite_config import load_config
from ship_mission.time_series import COLUMNS

LIMIT = 150.0  # [s] short missions keep the test fast

RUNS = ({}, {'psi0_deg': 90.0, 'current_speed': 0.2, 'current_direction_deg': 60.0},
        {'x0': 350.0, 'y0': 25.0, 'psi0_deg': 80.0})


@pytest.mark.parametrize('name, tail', [('paper_straight', 0), ('paper_straight', 2),
                                        ('paper_curved', 0), ('paper_curved', 1)])
def test_fleet_equals_run_batch_on_the_mmg_plant(name, tail):
    cfgs = [load_config(name, {'ship_sim': {**r, 'model_variant': 'mmg'}}) for r in RUNS]
    for cfg, got in zip(cfgs, run_fleet(cfgs, time_limit=LIMIT, scalar_tail=tail)):
        want = run_batch(cfg, time_limit=LIMIT)
        assert (len(got), got.complete, got.end_time) == (len(want), want.complete,
                                                          want.end_time)
        for c in COLUMNS:
            np.testing.assert_allclose(got[c], want[c], rtol=0.0, atol=1e-9, err_msg=c)


@pytest.mark.skipif(not compiled_fleet.available(), reason='jax is not installed')
def test_compiled_fleet_equals_run_batch_on_the_mmg_plant():
    cfgs = [load_config('paper_curved', {'ship_sim': {**r, 'model_variant': 'mmg'}})
            for r in RUNS]
    got_all = compiled_fleet.run_fleet_compiled(cfgs, time_limit=LIMIT, steps_per_call=64)
    for cfg, got in zip(cfgs, got_all):
        want = run_batch(cfg, time_limit=LIMIT)
        assert (len(got), got.complete, got.end_time, got.reason_kind) == (
            len(want), want.complete, want.end_time, want.reason_kind)
        for c in COLUMNS:
            np.testing.assert_allclose(got[c], want[c], rtol=0.0, atol=1e-9, err_msg=c)
