"""Metrics of a synthetic time series whose values were computed by hand."""

import math

import numpy as np
import pytest

from ship_common.angles import wrap_to_pi
from ship_mission.metrics import compute_metrics, format_metrics, mark_missing, SCALAR_METRICS
from ship_mission.time_series import TimeSeries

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


def _line(text, key):
    """Return what format_metrics printed for ``key`` (the rest of its line)."""
    rows = [ln.split(None, 1) for ln in text.splitlines()]
    return next(rest for name, rest in rows if name == key)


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
    assert 'time_to_complete_s' not in m
    assert m['missing'] == {'time_to_complete_s': 'the mission did not complete'}
    ts = TimeSeries(dict(SYNTH), False, 9.0, {}, 'sim-time limit 9 s reached before completion')
    assert compute_metrics(ts)['missing']['time_to_complete_s'] == (
        'the mission did not complete (sim-time limit 9 s reached before completion)')
    assert 'missing' not in compute_metrics(SYNTH)


def test_settling_that_never_happens_is_missing_with_why():
    data = dict(SYNTH, y_e=np.array([4.0, 3.0, 0.5, -0.5, 0.3, 1.5, 2.0, 2.0, 2.0, 2.0]))
    m = compute_metrics(data)
    assert m['settling_after_switch_s'] == {}
    assert m['missing'] == {'settling_after_switch_s.1': 'still outside 1 m at the end of the '
                                                         'series'}
    text = format_metrics(m)
    assert '{1: n/a}' in text and 'nan' not in text
    assert _line(text, 'settling_after_switch_s.1') == (
        'missing: still outside 1 m at the end of the series')
    # Three legs: leg 1 is still outside the band when leg 2 begins; leg 2 settles at once.
    data = dict(SYNTH, leg=np.array([0, 0, 0, 1, 1, 1, 2, 2, 2, 2], dtype=float),
                y_e=np.array([0.0, 0.0, 0.0, 0.5, 0.5, 3.0, 0.2, 0.2, 0.2, 0.2]))
    m = compute_metrics(data)
    assert m['settling_after_switch_s'] == {'2': 0.0}
    assert m['missing'] == {'settling_after_switch_s.1': 'still outside 1 m at the next switch'}


def test_heading_loops_count_full_turns_per_leg():
    from waypoint_manager.mission_check import heading_loops_per_leg
    # Leg 0: two full turns to starboard in 10 deg steps (720 deg, wrapped samples); leg 1:
    # a 350 deg swing to port and back (no loop); leg 2: 1.5 turns to port (1 loop).
    p0 = np.radians(np.arange(0.0, 721.0, 10.0))
    p1 = np.radians(np.concatenate((np.arange(0.0, -351.0, -10.0), np.arange(-340.0, 1.0, 10.0))))
    p2 = np.radians(np.arange(0.0, -541.0, -10.0))
    psi = np.concatenate((p0, p1, p2))
    leg = np.concatenate((np.zeros(len(p0)), np.ones(len(p1)), np.full(len(p2), 2.0)))
    from ship_common.angles import wrap_to_pi
    assert heading_loops_per_leg(wrap_to_pi(psi), leg) == {'0': 2, '1': 0, '2': 1}
    m = compute_metrics({'t': np.arange(len(psi), dtype=float), 'y_e': np.zeros(len(psi)),
                         'leg': leg, 'delta': np.zeros(len(psi)), 'psi': wrap_to_pi(psi)})
    assert m['heading_loops'] == 3 and m['heading_loops_per_leg']['1'] == 0
    assert compute_metrics(SYNTH)['heading_loops'] == 0


def test_jsonable_turns_nan_and_inf_into_null():
    from ship_mission.metrics import jsonable
    assert jsonable({'a': float('nan'), 'b': [1.0, float('inf')], 'c': {'d': 2}}) == {
        'a': None, 'b': [1.0, None], 'c': {'d': 2}}


def _series(n, **cols):
    """N samples 0.5 s apart, on one leg, with the given columns (arrays of length n)."""
    base = {'t': 0.5 * np.arange(n, dtype=float), 'y_e': np.zeros(n), 'leg': np.zeros(n),
            'delta': np.zeros(n), 'delta_c': np.zeros(n), 'psi': np.zeros(n),
            'psi_d': np.zeros(n), 'u': np.ones(n), 'v': np.zeros(n), 'u_r': np.ones(n),
            'complete': True}
    base.update({k: np.asarray(v, dtype=float) for k, v in cols.items()})
    return base


def test_no_samples_gives_no_number_but_why():
    m = compute_metrics(_series(0))
    numbers = {k: v for k, v in m.items() if k != 'missing'}
    assert numbers == {'complete': True, 'samples': 0}
    assert set(m['missing']) == set(SCALAR_METRICS) - {'complete', 'samples'} | {
        'cte_rms_per_leg_m', 'cte_max_per_leg_m', 'settling_after_switch_s',
        'heading_loops_per_leg'}
    assert m['missing']['rudder_saturated_share'] == 'needs at least 1 sample (have 0)'
    assert m['missing']['rudder_rate_mean_abs_deg_s'] == 'needs at least 2 samples (have 0)'
    assert m['missing']['time_to_complete_s'] == 'needs at least 1 sample (have 0)'
    text = format_metrics(m)
    assert _line(text, 'rudder_saturated_share') == 'missing: needs at least 1 sample (have 0)'
    assert 'nan' not in text.lower()
    # Not completed and empty: the first cause is the outcome.
    m = compute_metrics(dict(_series(0), complete=False))
    assert m['missing']['time_to_complete_s'] == 'the mission did not complete'


def test_one_sample_has_no_rudder_rate_and_no_spread():
    # t = 0, y_e = 0.4 m, rudder 0.2 rad, command 0.7 rad (beyond 35 deg = 0.611 rad).
    m = compute_metrics(_series(1, y_e=[0.4], delta=[0.2], delta_c=[0.7], u_r=[0.4]))
    assert m['missing'] == {'rudder_rate_mean_abs_deg_s': 'needs at least 2 samples (have 1)',
                            'rudder_reversals_per_min': 'needs at least 2 samples (have 1)',
                            'surge_through_water_std_m_s': 'needs at least 2 samples (have 1)'}
    assert m['samples'] == 1 and m['duration_s'] == 0.0 and m['time_to_complete_s'] == 0.0
    assert m['cte_rms_m'] == pytest.approx(0.4) and m['approach_time_s'] == 0.0
    assert m['rudder_mean_abs_deg'] == pytest.approx(math.degrees(0.2))
    assert m['rudder_saturated_share'] == 1.0
    assert m['surge_through_water_mean_m_s'] == pytest.approx(0.4)
    line = _line(format_metrics(m), 'rudder_rate_mean_abs_deg_s')
    assert line == 'missing: needs at least 2 samples (have 1)'


def test_two_samples_give_a_rate_a_share_and_a_spread():
    # rate |(-0.2 - 0.1) / 0.5| = 0.6 rad/s; one of two commands saturated; u_r 1.0 and 0.5:
    # std 0.25 m/s.
    m = compute_metrics(_series(2, delta=[0.1, -0.2], delta_c=[0.7, 0.0], u_r=[1.0, 0.5]))
    assert 'missing' not in m
    assert m['rudder_rate_mean_abs_deg_s'] == pytest.approx(math.degrees(0.6))
    assert m['rudder_saturated_share'] == 0.5
    assert m['rudder_mean_abs_deg'] == pytest.approx(math.degrees(0.15))
    assert m['surge_through_water_std_m_s'] == pytest.approx(0.25)
    assert m['duration_s'] == 0.5


def test_nan_samples_are_left_out_and_all_nan_is_missing():
    # One command lost (NaN): the share is of the three known ones, 1/3 (it was 1/4).
    m = compute_metrics(_series(4, delta_c=[0.7, np.nan, 0.0, 0.0]))
    assert m['rudder_saturated_share'] == pytest.approx(1.0 / 3.0)
    # Two samples at the same time: no rate between them; (0.1/0.5 + 0/0.5) / 2 = 0.1 rad/s.
    m = compute_metrics(dict(_series(4, delta=[0.0, 0.1, 0.5, 0.5]),
                             t=np.array([0.0, 0.5, 0.5, 1.0])))
    assert m['rudder_rate_mean_abs_deg_s'] == pytest.approx(math.degrees(0.1))
    nan = np.full(3, np.nan)
    m = compute_metrics(_series(3, y_e=nan, delta=nan, delta_c=nan, psi_d=nan, u=nan, u_r=nan))
    assert m['missing']['cte_rms_m'] == 'no finite y_e sample (of 3)'
    assert m['missing']['approach_time_s'] == 'no finite y_e sample (of 3)'
    assert m['missing']['cte_rms_per_leg_m.0'] == 'no finite y_e sample (of 3)'
    assert m['missing']['rudder_rate_mean_abs_deg_s'] == (
        'no two consecutive finite rudder samples with dt > 0 (of 3)')
    assert m['missing']['rudder_saturated_share'] == 'no finite rudder command sample (of 3)'
    assert m['missing']['speed_over_ground_mean_m_s'] == 'no finite velocity sample (of 3)'
    assert m['cte_rms_per_leg_m'] == {}
    assert 'nan' not in format_metrics(m)
    assert not [v for v in m.values() if isinstance(v, float) and not math.isfinite(v)]


def test_a_missing_input_is_the_reason_given():
    # A bag without /rudder_angle and without the scenario (no legs): its metrics say what
    # they need, not that the NaN column had no finite sample; the per-leg entries go with
    # their metric.
    nan = np.full(3, np.nan)
    m = compute_metrics(_series(3, delta=nan, y_e=[2.0, np.nan, np.nan]))
    assert m['missing']['rudder_mean_abs_deg'] == 'no finite rudder angle sample (of 3)'
    out = mark_missing(m, {'delta': '/rudder_angle', 'leg': 'the scenario'})
    assert out['missing']['rudder_mean_abs_deg'] == 'needs /rudder_angle'
    assert out['missing']['rudder_rate_mean_abs_deg_s'] == 'needs /rudder_angle'
    assert out['missing']['cte_rms_per_leg_m'] == 'needs the scenario'
    assert 'cte_rms_per_leg_m' not in out and 'heading_loops' not in out
    assert not [k for k in out['missing'] if '.' in k]
    assert m['missing']['rudder_mean_abs_deg'].startswith('no finite')   # m is not changed


def test_scalar_metrics_lists_every_number():
    m = compute_metrics(SYNTH)
    scalars = [k for k, v in m.items() if isinstance(v, (bool, int, float))]
    assert sorted(scalars) == sorted(k for k in SCALAR_METRICS if k in m)
    assert set(SCALAR_METRICS) - set(m) == {'surge_through_water_mean_m_s',
                                            'surge_through_water_std_m_s'}   # no u_r in SYNTH


def _batch_series(rng: np.random.Generator, n: int, kind: str) -> TimeSeries:
    """A series with every batch column: legs that switch, a rudder that swings."""
    t = np.arange(n) * 0.1
    leg = np.minimum(np.arange(n) * 4 // max(n, 1), 3).astype(float)
    y_e = 3.0 * np.exp(-t / 20.0) * np.cos(t / 3.0) + rng.normal(0.0, 0.3, n)
    psi = wrap_to_pi(0.4 * np.sin(t / 7.0) + rng.normal(0.0, 0.01, n))
    if kind == 'loops':             # turning 720 deg on one leg, then back
        psi = wrap_to_pi(np.linspace(0.0, 4.5 * math.pi, n))
        leg = np.where(np.arange(n) < n - 5, 0.0, 1.0)
    if kind == 'far':               # never within the approach band
        y_e = y_e + 50.0
    if kind == 'unsettled':         # outside the settle band at every switch
        y_e = np.where(np.abs(y_e) > 1.0, y_e, 1.5)
    delta = np.clip(0.3 * np.sin(t / 2.0) + rng.normal(0.0, 0.01, n), -0.61, 0.61)
    data = {'t': t, 'y_e': y_e, 'psi': psi, 'psi_d': psi + rng.normal(0.0, 0.05, n),
            'delta': delta, 'delta_c': delta * 1.2, 'leg': leg,
            'u': 7.0 + rng.normal(0.0, 0.1, n), 'v': rng.normal(0.0, 0.2, n),
            'u_r': 7.0 + rng.normal(0.0, 0.05, n)}
    if kind == 'nan':               # goes through compute_metrics alone
        data['y_e'][n // 2] = math.nan
    complete = kind in ('plain', 'loops')
    return TimeSeries(data, complete, float(t[-1]) if n else 0.0, {'guidance_law': 'ilos'},
                      '' if complete else 'sim-time limit 1500 s reached before completion')


def test_the_batch_metrics_are_compute_metrics_without_the_per_leg_dicts():
    from ship_mission.metrics import scalar_metrics, scalar_metrics_batch
    rng = np.random.default_rng(7)
    kinds = ['plain', 'loops', 'far', 'unsettled', 'nan', 'incomplete']
    series = [_batch_series(rng, n, kinds[i % len(kinds)])
              for i, n in enumerate([400, 1, 2, 37, 1200, 900, 401, 650, 3, 1000, 64, 800])]
    series.append(TimeSeries({'t': np.arange(5.0), 'y_e': np.zeros(5), 'psi': np.zeros(5),
                              'delta': np.zeros(5), 'leg': np.zeros(5)}, True, 4.0))
    loops: list = []
    fast = scalar_metrics_batch(series, 0.6, loops=loops)
    seen = set()
    for ts, a, n_loops in zip(series, fast, loops):
        b = scalar_metrics(ts, 0.6)
        assert a.keys() == b.keys()
        assert list(a) == list(b)           # the same order: the rows' columns
        assert a.get('missing') == b.get('missing')
        assert n_loops == b.get('heading_loops')
        for key, value in a.items():
            if isinstance(value, float):
                assert abs(value - b[key]) <= 1e-9 * max(1.0, abs(b[key])), key
                assert type(value) is type(b[key]), key
            else:
                assert value == b[key], key
        seen.update(b.get('missing', {}))
    # The cases above are there: loops counted, no approach, unsettled switches, NaN.
    assert any(n for n in loops)
    assert {'approach_time_s', 'settling_after_switch_s.1', 'time_to_complete_s'} <= seen


def test_rudder_reversals_on_the_turning_points_alone():
    from ship_mission.metrics import REVERSAL_BAND_RAD, rudder_reversals, turning_points
    rng = np.random.default_rng(3)
    counted = 0
    for k in range(300):
        n = int(rng.integers(0, 400))
        steps = rng.normal(0.0, REVERSAL_BAND_RAD * rng.choice([0.3, 1.0, 3.0]), n)
        steps[rng.random(n) < 0.2] = 0.0                # plateaus
        x = np.cumsum(steps) if k % 3 else np.round(np.cumsum(steps), 4)
        assert rudder_reversals(turning_points(x)) == rudder_reversals(x)
        counted += rudder_reversals(x)
    assert counted > 1000
    x = np.array([0.0, 1.0, 2.0, 2.0, 1.0, 0.0, 0.0, 3.0])
    assert list(turning_points(x)) == [0.0, 2.0, 2.0, 0.0, 0.0, 3.0]
