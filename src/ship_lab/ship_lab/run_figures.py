"""
The paper's figures of in-process runs: batch_run's missions drawn as analyze_bag draws bags.

``ros2 run ship_lab run_figures --scenarios NAME [NAME ...] --out DIR`` runs each scenario
in-process (:func:`ship_mission.closed_loop.run_batch`, the runs of ``batch_run``) and draws
Figs. 5-8 (:func:`ship_lab.plots.draw_figures`, the figures ``analyze_bag --out`` draws of a
bag; several scenarios overlaid) into DIR. ``batch_run`` itself draws nothing: it belongs to
the mission package, which a vessel installs without matplotlib or the laboratory.
Exit status: 0 when every figure was written, 1 when a run failed to compute or a file could
not be written, 2 for bad arguments.
"""

import argparse
import os
import sys
from dataclasses import dataclass

from ship_common import cli
from ship_common.interrupts import interruptible
from ship_common.params import ParameterError
from ship_common.scenario import ScenarioError
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config, SuiteConfig
from ship_mission.time_series import TimeSeries


@dataclass
class Run:
    """One in-process run, as the figures take it."""

    series: TimeSeries
    config: SuiteConfig


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of ``run_figures``."""
    ap = argparse.ArgumentParser(prog='run_figures', description=__doc__.splitlines()[1])
    cli.add_scenarios(ap, required=True)
    cli.add_out(ap, 'the figures', default_text='out/figures')
    return ap


@interruptible('run_figures')
def main(argv: list[str] | None = None) -> int:
    """Command line of ``run_figures``."""
    ap = build_parser()
    args = ap.parse_args(argv)
    cli.check_required(ap, args)
    try:
        cfgs = [load_config(s) for s in args.scenarios]
    except (ParameterError, ScenarioError) as exc:
        print('run_figures: %s' % str(exc).splitlines()[0], file=sys.stderr)
        return 2
    from ship_lab.plots import draw_figures
    runs = [Run(run_batch(c), c) for c in cfgs]
    out = args.out or os.path.join('out', 'figures')
    try:
        for p in draw_figures(runs, out):
            print('written: %s' % p)
    except OSError as exc:
        print('run_figures: cannot write output: %s' % exc, file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
