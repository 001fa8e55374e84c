"""Campaign axes of issue 19: the seed, sensor and sea-state keys, run through run_batch."""

import pytest

from ship_lab.campaign import expand_spec, run_chunk, SpecError


def test_seed_and_sea_state_axes_expand_and_run():
    base, runs, opts = expand_spec({
        'base': 'paper_straight', 'time_limit': 20.0,
        'axes': {'seed': [1, 2], 'wave_yaw_rms_deg': [0.0, 0.2], 'sensor_noise': [True],
                 'wave_filter': ['none']}})
    assert len(runs) == 4 and runs[0]['seed'] == 1 and isinstance(runs[0]['seed'], int)
    rows, _ = run_chunk(base, list(enumerate(runs)), opts['time_limit'])
    assert [(r['seed'], r['wave_yaw_rms_deg'], r['sensor_noise']) for r in rows] == [
        (1, 0.0, True), (1, 0.2, True), (2, 0.0, True), (2, 0.2, True)]
    assert all(r['wave_filter'] == 'none' for r in rows)
    # The waves cost rudder; two seeds of the same sea differ.
    assert rows[1]['rudder_rate_mean_abs_deg_s'] > rows[0]['rudder_rate_mean_abs_deg_s']
    assert rows[1]['rudder_rate_mean_abs_deg_s'] != rows[3]['rudder_rate_mean_abs_deg_s']
    assert rows[0]['rudder_reversals_per_min'] is not None


@pytest.mark.parametrize('axes, match', [
    ({'seed': [1.5]}, 'whole number'), ({'sensor_noise': [1]}, 'true or false'),
    ({'wave_filter': [3]}, 'not a name')])
def test_bad_sea_axis_values_are_refused(axes, match):
    with pytest.raises(SpecError, match=match):
        expand_spec({'base': 'paper_straight', 'axes': axes})
