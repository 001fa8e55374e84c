"""The vectorised closed loop equals the scalar in-process runner, run by run."""

import numpy as np
import pytest

from ship_mission.closed_loop import run_batch
from ship_mission.fleet import batch_key, run_fleet
from ship_mission.suite_config import load_config
from ship_mission.time_series import COLUMNS
from same_run import assert_same_run

LIMIT = 150.0  # [s] short missions keep the test fast


def _variants(name, variant):
    runs = [{}, {'psi0_deg': 90.0, 'current_speed': 0.2, 'current_direction_deg': 60.0},
            {'y0': 30.0, 'psi0_deg': -40.0},
            # Starts near the end and ends long before the others (masking): on the straight
            # legs it passes waypoint 3 off the path and fails (issue 9's completion rule),
            # on the spline it completes.
            {'x0': 350.0, 'y0': 25.0, 'psi0_deg': 80.0}]
    return [load_config(name, {'ship_sim': {**r, 'model_variant': variant},
                               'vf_guidance': {'delta': 12.0 if 'y0' in r else 6.5}})
            for r in runs]


@pytest.mark.parametrize('name, variant, tail', [('paper_straight', 'literal', 0),
                                                 ('paper_curved', 'literal', 0),
                                                 ('paper_straight', 'consistent', 0),
                                                 ('paper_straight', 'literal', 2)])
def test_fleet_equals_run_batch(name, variant, tail):
    # tail 0: arrays to the end; tail 2: the last two runs go on alone with floats.
    cfgs = _variants(name, variant)
    fleet = run_fleet(cfgs, time_limit=LIMIT, scalar_tail=tail)
    ends = set()
    for cfg, got in zip(cfgs, fleet):
        want = run_batch(cfg, time_limit=LIMIT)
        assert (len(got), got.complete, got.end_time) == (len(want), want.complete,
                                                          want.end_time)
        for c in COLUMNS:
            np.testing.assert_allclose(got[c], want[c], rtol=0.0, atol=1e-9, err_msg=c)
        ends.add(got.end_time)
        assert (got.reason, got.reason_kind) == (want.reason, want.reason_kind)
    assert len(ends) > 1          # the runs did end at different times
    last = fleet[-1]
    assert last.end_time < LIMIT
    assert (last.complete if name == 'paper_curved'
            else last.reason_kind == 'off_path')
    assert not all(ts.complete for ts in fleet)


def test_fleet_refuses_runs_that_cannot_share_a_batch():
    a = load_config('paper_straight')
    b = load_config('paper_straight', {'ship_sim': {'model_variant': 'consistent'}})
    assert batch_key(a) != batch_key(b)
    with pytest.raises(ValueError, match='per-run fields'):
        run_fleet([a, b])
    with pytest.raises(ValueError, match='unknown columns'):
        run_fleet([a], columns=('t', 'nope'))


def test_fleet_equals_run_batch_on_the_whole_paper_mission():
    cfgs = [load_config('paper_straight'),
            load_config('paper_straight', {'ship_sim': {'psi0_deg': 60.0}})]
    for cfg, got in zip(cfgs, run_fleet(cfgs, scalar_tail=0)):
        want = run_batch(cfg)
        assert got.complete and want.complete and got.end_time == want.end_time
        for c in COLUMNS:
            np.testing.assert_allclose(got[c], want[c], rtol=0.0, atol=1e-9, err_msg=c)


@pytest.mark.parametrize('path_type, law, tail', [('hermite', 'vector_field', 0),
                                                  ('straight', 'los', 2)])
def test_fleet_runs_the_mission_checks_and_ends_runs_where_run_batch_does(path_type, law, tail):
    # Infeasible currents (ended by the confirmed verdict, each with its own leg and numbers),
    # a feasible one, and one that starts off the path; tail 2 hands the checks' state over
    # to the scalar loop.
    currents = [(0.4, 180.0), (0.6, 90.0), (0.5, 45.0), (0.2, 30.0), (0.45, 270.0)]
    cfgs = [load_config('paper_straight', {
        'ship_sim': {'current_speed': vc, 'current_direction_deg': d},
        'waypoint_manager': {'path_type': path_type}, 'vf_guidance': {'guidance_law': law}})
        for vc, d in currents]
    limit = 100.0      # the verdicts come at 70 s
    fleet = run_fleet(cfgs, time_limit=limit, scalar_tail=tail)
    kinds = []
    for cfg, got in zip(cfgs, fleet):
        want = run_batch(cfg, time_limit=limit)
        assert_same_run(got, want)
        kinds.append(got.reason_kind)
    assert kinds.count('infeasible') >= 3 and 'time_limit' in kinds
