"""The feasibility check on a slice of the current sweep: no false alarm, no missed verdict."""

import pytest

from ship_lab.feasibility_sweep import main, report, run_sweep, sweep_configs

#: (speed [m/s], toward [deg]): feasible ones that were falsely failed or are slow (0.4 m/s
#: toward 315 deg was failed at 59 s from a 0.41 m/s estimate toward 306 deg before the
#: verdict had to hold for 20 s), and clearly infeasible ones.
FEASIBLE = [(0.4, 315.0), (0.3, 180.0), (0.4, 0.0), (0.2, 90.0)]
INFEASIBLE = [(0.4, 180.0), (0.6, 90.0), (0.5, 180.0)]


def test_a_slice_of_the_sweep_has_no_false_alarm_and_ends_every_infeasible_run_early():
    # Both paths and both laws, paired (straight with the vector field, the spline with LOS)
    # to keep the test short; the full sweep is ``feasibility_sweep`` (docs/fast_lab.md).
    cfgs = []
    for speed, direction in FEASIBLE + INFEASIBLE:
        for path, law in (('straight', 'vector_field'), ('hermite', 'los')):
            cfgs += sweep_configs('paper_straight', [speed], [direction], [path], [law], 150.0)
    verdicts = run_sweep(cfgs)
    text, counts = report(verdicts, 100.0)
    assert counts == {'ok': len(cfgs), 'false alarm': 0, 'missed': 0, 'late': 0}, text
    for v in verdicts:
        assert v.truly_feasible == ((v.speed, v.direction_deg) in FEASIBLE), text
        if not v.truly_feasible:
            assert v.kind == 'infeasible' and 70.0 - 1e-9 <= v.end_time <= 100.0, text
            assert v.reason.startswith('infeasible leg '), text
        else:
            assert v.kind in ('time_limit', 'completed'), text


def test_the_sweep_tool_refuses_bad_arguments_with_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(['--speeds', 'fast'])
    assert info.value.code == 2
    assert main(['--time-limit', '-5']) == 2
    assert main(['--scenario', 'no_such_scenario']) == 2
    assert 'not found' in capsys.readouterr().err
