"""Closed loop without ROS: the paper's scenarios reach the last waypoint, with thresholds."""

import math

import pytest

from ship_mission.closed_loop import run_batch
from ship_mission.metrics import compute_metrics, format_metrics
from ship_mission.suite_config import load_config


@pytest.fixture(scope='module')
def results():
    out = {}
    for name in ('paper_straight', 'paper_curved'):
        ts = run_batch(load_config(name))
        out[name] = (ts, compute_metrics(ts))
        print('\n%s\n%s' % (name, format_metrics(out[name][1])))
    return out


# Measured (README, Results): time, RMS and max after the approach, saturated share; pinned
# within about 10 % so that a change to a core that moves them is seen.
@pytest.mark.parametrize('name, time_s, rms, max_, sat', [
    ('paper_straight', 586.5, 0.72, 2.50, 0.047),
    ('paper_curved', 570.2, 0.36, 1.00, 0.054),
])
def test_paper_scenarios_reach_the_last_waypoint(results, name, time_s, rms, max_, sat):
    ts, m = results[name]
    assert ts.complete
    assert m['time_to_complete_s'] == pytest.approx(time_s, rel=0.02)
    assert m['cte_rms_after_approach_m'] == pytest.approx(rms, rel=0.10)
    assert m['cte_max_after_approach_m'] == pytest.approx(max_, rel=0.10)
    assert m['rudder_saturated_share'] == pytest.approx(sat, rel=0.10)
    assert m['surge_through_water_mean_m_s'] == pytest.approx(0.41, abs=0.01)
    # The ship starts 17.5 m (straight) / 12.4 m (curved) to port of the first leg.
    assert ts['y_e'][0] < -10.0
    assert all(abs(d) <= math.radians(35.0) + 1e-12 for d in ts['delta_c'])


def test_curved_path_follows_more_closely_than_straight_legs(results):
    # The paper's finding (section 6, Fig. 8): smaller cross-track errors on the spline.
    assert (results['paper_curved'][1]['cte_rms_after_approach_m']
            < results['paper_straight'][1]['cte_rms_after_approach_m'])
    assert (results['paper_curved'][1]['cte_max_after_approach_m']
            < results['paper_straight'][1]['cte_max_after_approach_m'])


def test_crab_compensation_matters_in_a_cross_current():
    with_beta = compute_metrics(run_batch(load_config('cross_current')))
    without = compute_metrics(run_batch(load_config(
        'cross_current', {'vf_guidance': {'crab_source': 'none'}})))
    assert with_beta['complete'] and without['complete']
    # Without eq. (43)'s beta the ship settles off the path, down-current (measured 0.40 m
    # with it, 3.61 m without).
    assert with_beta['cte_rms_after_approach_m'] == pytest.approx(0.40, rel=0.10)
    assert without['cte_rms_after_approach_m'] == pytest.approx(3.61, rel=0.10)


def test_course_unstable_variant_is_held_on_the_path():
    ts = run_batch(load_config('paper_straight', {'ship_sim': {'model_variant': 'consistent'}}))
    m = compute_metrics(ts)
    assert ts.complete
    assert m['cte_rms_after_approach_m'] == pytest.approx(0.58, rel=0.10)   # measured


def test_time_limit_stops_an_unfinished_mission():
    ts = run_batch(load_config('paper_straight'), time_limit=50.0)
    assert not ts.complete
    assert ts.end_time == pytest.approx(50.0)


def test_batch_run_prints_why_a_metric_is_missing(tmp_path, capsys):
    # short_two_legs cut at 0.1 s: two states (t = 0, 0.1 s), 5 m off the first leg, not
    # completed. batch_run exits 1 and says why there is no completion time or approach; the
    # JSON holds no NaN (it is strict JSON) and lists the same reasons.
    import json
    from ship_mission.closed_loop import main
    from ship_common.scenario import resolve_scenario
    scenario = tmp_path / 'cut.yaml'
    text = open(resolve_scenario('short_two_legs'), encoding='utf-8').read()
    scenario.write_text(text.replace('time_limit: 400.0', 'time_limit: 0.1'))
    out = tmp_path / 'm.json'
    assert main(['--scenarios', str(scenario), '--json', str(out)]) == 1
    printed = capsys.readouterr().out
    lines = {ln.split(None, 1)[0]: ln.split(None, 1)[1] for ln in printed.splitlines()
             if ln.startswith('  ') and len(ln.split(None, 1)) == 2}
    assert lines['time_to_complete_s'] == (
        'missing: the mission did not complete (sim-time limit 0.1 s reached before completion)')
    assert lines['approach_time_s'] == 'missing: never within 1 m of the path'
    assert lines['samples'] == '2' and lines['cte_max_m'] == '5'
    assert float(lines['cte_rms_m']) == pytest.approx(5.0, abs=0.02)
    assert 'nan' not in printed
    m = json.loads(out.read_text(), parse_constant=lambda c: pytest.fail('JSON has ' + c))
    m = m['cut']
    assert m['missing']['approach_time_s'] == 'never within 1 m of the path'
    assert 'time_to_complete_s' not in m and m['samples'] == 2


def test_batch_run_refuses_a_bad_scenario_in_one_line_with_2(tmp_path, capsys):
    from ship_mission.closed_loop import main
    assert main(['--scenarios', 'no_such_scenario']) == 2
    err = capsys.readouterr().err
    assert err.startswith("batch_run: scenario 'no_such_scenario' not found") and (
        err.count('\n') == 1)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('vf_guidance:\n  ros__parameters: {delta: -1.0}\n')
    assert main(['--scenarios', 'short_two_legs', str(bad)]) == 2    # checked before any run
    out, err = capsys.readouterr()
    # The refused value names its file and section (and its parameter), on one line.
    assert err == 'batch_run: scenario %s: vf_guidance.delta: must be > 0, got -1\n' % bad
    assert out == ''


BLOW_UP = """mission:
  ros__parameters:
    time_limit: 75.0
    control_period: 1.0
ship_sim:
  ros__parameters:
    model_variant: mmg
    control_period: 1.0
    integration_step: 1.0
    u0: 5.0
    desired_speed: 5.0
    current_speed: 4.5
    current_direction_deg: 0.0
waypoint_manager:
  ros__parameters:
    waypoints_ned: [10.0, 5.0, 40.0, 5.0, 70.0, 5.0]
"""


def test_a_state_that_blows_up_inside_a_step_ends_the_run_as_diverged(tmp_path):
    # 1 s RK4 steps of the MMG plant at 5 m/s in a 4.5 m/s current: an RK4 stage reaches
    # inf and math.cos(inf) raised ValueError out of run_batch (and the fleet's scalar tail).
    from ship_mission.fleet import run_fleet
    path = tmp_path / 'blow_up.yaml'
    path.write_text(BLOW_UP)
    cfg = load_config(str(path))
    ts = run_batch(cfg)
    assert ts.reason_kind == 'diverged' and not ts.complete
    assert ts.reason.startswith('the plant state became NaN or infinite at ')
    assert 0.0 < ts.end_time < 75.0
    (fleet,) = run_fleet([cfg])         # one run: the scalar tail from the start
    assert (fleet.reason_kind, fleet.reason, fleet.end_time) == (ts.reason_kind, ts.reason,
                                                                 ts.end_time)
