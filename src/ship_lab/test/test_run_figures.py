"""run_figures: the paper's figures of an in-process run, as analyze_bag draws them of a bag."""

import os

from ship_lab.run_figures import main


def test_the_figures_of_an_in_process_run_are_written(tmp_path, capsys):
    assert main(['--scenarios', 'short_two_legs', '--out', str(tmp_path)]) == 0
    for name in ('fig5_trajectory.png', 'fig6_heading_speed.png', 'fig7_course_crab.png',
                 'fig8_cte_rudder.png'):
        assert os.path.getsize(tmp_path / name) > 10_000


def test_an_unknown_scenario_is_one_line_and_exit_2(capsys):
    assert main(['--scenarios', 'no_such_scenario']) == 2
    assert capsys.readouterr().err.startswith('run_figures: ')
