"""The compiled fleet (JAX) equals the scalar in-process runner, run by run, with the checks on."""

import pytest

from ship_mission import compiled_fleet
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config
from same_run import assert_same_run

pytestmark = pytest.mark.skipif(not compiled_fleet.available(),
                                reason='jax is not installed (requirements.txt pins it)')

LIMIT = 100.0  # [s] the infeasible verdicts come at 70 s


def _runs(path_type, variant, law):
    # Infeasible currents (ended by the confirmed verdict, each with its own leg and numbers),
    # feasible ones, a start off the path, and one near the end that passes waypoint 6 off
    # the path on the straight legs (on the spline it stays beyond the centre of the last
    # bend, where the projection falls back to bisection): the runs end at different steps,
    # for different reasons, and are frozen while the others go on.
    ship = [{'current_speed': 0.4, 'current_direction_deg': 180.0},
            {'current_speed': 0.6, 'current_direction_deg': 90.0},
            {'current_speed': 0.5, 'current_direction_deg': 45.0},
            {'current_speed': 0.2, 'current_direction_deg': 30.0},
            {'current_speed': 0.45, 'current_direction_deg': 270.0},
            {'y0': 30.0, 'psi0_deg': -40.0},
            {'x0': 350.0, 'y0': 25.0, 'psi0_deg': 80.0}]
    return [load_config('paper_straight', {
        'ship_sim': {**s, 'model_variant': variant},
        'waypoint_manager': {'path_type': path_type},
        'vf_guidance': {'guidance_law': law, 'delta': 12.0 if 'y0' in s else 6.5}})
        for s in ship]


@pytest.mark.parametrize('path_type, variant, law', [('straight', 'literal', 'vector_field'),
                                                     ('hermite', 'literal', 'vector_field'),
                                                     ('straight', 'consistent', 'ilos'),
                                                     ('hermite', 'literal', 'alos')])
def test_compiled_fleet_equals_run_batch(path_type, variant, law):
    cfgs = _runs(path_type, variant, law)
    # 32 steps a call: the runs end inside calls and across their boundaries.
    got_all = compiled_fleet.run_fleet_compiled(cfgs, time_limit=LIMIT, steps_per_call=32)
    kinds, ends = [], set()
    for cfg, got in zip(cfgs, got_all):
        want = run_batch(cfg, time_limit=LIMIT)
        assert_same_run(got, want)
        kinds.append(got.reason_kind)
        ends.add(got.end_time)
    assert kinds.count('infeasible') >= 3 and 'time_limit' in kinds and len(ends) > 1
    assert path_type == 'hermite' or 'off_path' in kinds


def test_compiled_fleet_re_packs_the_runs_still_going():
    # 20 runs in a batch of 32; 17 end at 70 s (infeasible or off the path), 3 go on to the
    # limit in a batch of 8: the re-packed runs equal run_batch.
    cfgs = _runs('straight', 'literal', 'vector_field')
    cfgs = cfgs[:5] * 3 + cfgs[5:] + cfgs[3:4] * 3
    got_all = compiled_fleet.run_fleet_compiled(cfgs, time_limit=LIMIT, steps_per_call=64)
    for cfg, got in zip(cfgs, got_all):
        want = run_batch(cfg, time_limit=LIMIT)
        assert_same_run(got, want)


def test_compiled_fleet_refuses_what_it_does_not_model():
    a = load_config('paper_straight')
    b = load_config('paper_straight', {'ship_sim': {'model_variant': 'consistent'}})
    with pytest.raises(ValueError, match='per-run fields'):
        compiled_fleet.run_fleet_compiled([a, b])
    with pytest.raises(ValueError, match='unknown columns'):
        compiled_fleet.run_fleet_compiled([a], columns=('t', 'nope'))
    notch = load_config('paper_straight', {'heading_autopilot': {'wave_filter': 'notch'}})
    with pytest.raises(ValueError, match='wave filter'):
        compiled_fleet.run_fleet_compiled([notch])
