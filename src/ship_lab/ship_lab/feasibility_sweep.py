"""
Does the feasibility check tell the truth? A sweep of currents, judged against the triangle.

``feasibility_sweep [--scenario NAME] [--speeds ...] [--directions ...] [--paths ...]
[--laws ...] [--time-limit S] [--deadline S]`` runs the base scenario (``--scenario``, default
``paper_straight``) under every combination of current speed and direction (toward), path type
and guidance law, in batches with :func:`ship_mission.fleet.run_fleet` (the same mission checks
as ``run_batch``),
and compares each run's end with the truth of the velocity triangle
(:func:`waypoint_manager.mission_check.along_track_speed` with the true current and the desired
speed through the water, on every leg): a run is *truly infeasible* when some leg's along-track
speed over ground is below ``min_progress_speed`` (or has no root).

It prints one line per run and a summary, and exits 0 only when no truly feasible run was
failed as infeasible (a false alarm) and every truly infeasible run was ended as infeasible
within ``--deadline`` seconds of sim time (default 100 s); 1 otherwise; 2 for bad arguments.
"""

import argparse
import itertools
import math
import sys
import time
from dataclasses import dataclass
from typing import Sequence

from ship_common import cli
from ship_common.interrupts import interruptible
from ship_common.params import ParameterError
from ship_common.scenario import ScenarioError
from ship_mission.fleet import batch_key, run_fleet
from ship_mission.suite_config import load_config, SuiteConfig
from ship_mission.time_series import INFEASIBLE
from vf_guidance.guidance import LAW_NAMES
from waypoint_manager.mission_check import along_track_speed, leg_directions

SPEEDS = (0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6)                       # [m/s]
DIRECTIONS = (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)   # [deg] toward
PATHS = ('straight', 'hermite')
LAWS = ('vector_field', 'los')
#: Sim time [s] within which a truly infeasible run must be ended as infeasible.
DEADLINE_S = 100.0


@dataclass(frozen=True)
class Verdict:
    """One run of the sweep: its inputs, the truth and how it ended."""

    speed: float            #: current speed [m/s]
    direction_deg: float    #: current direction (toward) [deg]
    path_type: str
    law: str
    worst_speed: float      #: true along-track speed of the worst leg [m/s] (NaN: no root)
    truly_feasible: bool
    kind: str               #: reason_kind of the run
    end_time: float         #: [s]
    reason: str

    def judged(self, deadline: float) -> str:
        """Judge this run: 'false alarm', 'missed', 'late' or 'ok'."""
        if self.truly_feasible:
            return 'false alarm' if self.kind == INFEASIBLE else 'ok'
        if self.kind != INFEASIBLE:
            return 'missed'
        return 'late' if self.end_time > deadline else 'ok'


def true_worst_speed(cfg: SuiteConfig) -> float:
    """Along-track speed [m/s] of the worst leg in the run's true current (NaN: no root)."""
    b = math.radians(cfg.ship.current_direction_deg)
    vn, ve = cfg.ship.current_speed * math.cos(b), cfg.ship.current_speed * math.sin(b)
    worst = math.inf
    for g in leg_directions(cfg.waypoints.waypoints()):
        s = along_track_speed(cfg.ship.desired_speed, vn, ve, g)[0]
        if math.isnan(s):
            return math.nan
        worst = min(worst, s)
    return worst


def sweep_configs(base: str, speeds: Sequence[float], directions: Sequence[float],
                  paths: Sequence[str], laws: Sequence[str],
                  time_limit: float) -> list[SuiteConfig]:
    """Build (and validate) the sweep's configurations, in grid order."""
    return [load_config(base, {'ship_sim': {'current_speed': float(s),
                                            'current_direction_deg': float(d)},
                               'waypoint_manager': {'path_type': p},
                               'vf_guidance': {'guidance_law': law},
                               'mission': {'time_limit': float(time_limit)}})
            for s, d, p, law in itertools.product(speeds, directions, paths, laws)]


def run_sweep(cfgs: Sequence[SuiteConfig]) -> list[Verdict]:
    """Run the configurations in batches (run_fleet); return one verdict per run, in order."""
    groups: dict[tuple, list[int]] = {}
    for i, cfg in enumerate(cfgs):
        groups.setdefault(batch_key(cfg), []).append(i)
    out: list[Verdict | None] = [None] * len(cfgs)
    for members in groups.values():
        series = run_fleet([cfgs[i] for i in members], columns=('t',))
        for i, ts in zip(members, series):
            cfg = cfgs[i]
            worst = true_worst_speed(cfg)
            out[i] = Verdict(cfg.ship.current_speed, cfg.ship.current_direction_deg,
                             cfg.waypoints.path_type, cfg.guidance.guidance_law, worst,
                             worst >= cfg.checks.min_progress_speed, ts.reason_kind,
                             ts.end_time, ts.reason)
    return [v for v in out if v is not None]


def report(verdicts: Sequence[Verdict], deadline: float) -> tuple[str, dict[str, int]]:
    """One line per run and the counts of each judgement."""
    lines = ['speed dir  path     law          truth      worst  end     kind        judged']
    counts = {'ok': 0, 'false alarm': 0, 'missed': 0, 'late': 0}
    for v in verdicts:
        j = v.judged(deadline)
        counts[j] += 1
        lines.append('%.2f %5.0f %-8s %-12s %-10s %6.3f %7.1f %-11s %s' % (
            v.speed, v.direction_deg, v.path_type, v.law,
            'feasible' if v.truly_feasible else 'infeasible', v.worst_speed, v.end_time,
            v.kind, j if j != 'ok' else ''))
    feas = sum(v.truly_feasible for v in verdicts)
    infeasible_ends = [v.end_time for v in verdicts
                       if not v.truly_feasible and v.kind == INFEASIBLE]
    lines.append('feasibility_sweep: %d runs: %d truly feasible (%d false alarms), %d truly '
                 'infeasible (%d missed, %d ended after %.0f s); infeasible verdicts at '
                 '%s s' % (len(verdicts), feas, counts['false alarm'], len(verdicts) - feas,
                           counts['missed'], counts['late'], deadline,
                           '%.1f-%.1f' % (min(infeasible_ends), max(infeasible_ends))
                           if infeasible_ends else 'none'))
    return '\n'.join(lines), counts


def _floats(text: str) -> list[float]:
    try:
        vals = [float(v) for v in text.split(',') if v.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError('expected comma-separated numbers, got %r'
                                         % text) from None
    if not vals or not all(math.isfinite(v) for v in vals):
        raise argparse.ArgumentTypeError('expected finite numbers, got %r' % text)
    return vals


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser (module docstring)."""
    ap = argparse.ArgumentParser(prog='feasibility_sweep', description=__doc__.splitlines()[1])
    cli.add_scenario(ap, default='paper_straight', what='the base of every run',
                     aliases=('--base',))
    ap.add_argument('--speeds', type=_floats, default=list(SPEEDS), metavar='V,...',
                    help='current speeds [m/s] (default 0-0.6 by 0.1)')
    ap.add_argument('--directions', type=_floats, default=list(DIRECTIONS), metavar='DEG,...',
                    help='current directions, toward [deg] (default every 45)')
    ap.add_argument('--paths', nargs='+', default=list(PATHS), metavar='PATH',
                    help='path types, space- or comma-separated (default: %s)' % ' '.join(PATHS))
    cli.add_laws(ap, LAW_NAMES, default=LAWS)
    ap.add_argument('--time-limit', type=float, default=1500.0, metavar='S',
                    help='sim-time limit per run [s] (default 1500)')
    ap.add_argument('--deadline', type=float, default=DEADLINE_S, metavar='S',
                    help='sim time by which an infeasible run must be ended [s] (default 100)')
    return ap


@interruptible('feasibility_sweep')
def main(argv: list[str] | None = None) -> int:
    """Command line (module docstring)."""
    args = build_parser().parse_args(argv)
    if not (math.isfinite(args.time_limit) and args.time_limit > 0):
        print('feasibility_sweep: --time-limit must be a positive number of seconds',
              file=sys.stderr)
        return 2
    try:
        cfgs = sweep_configs(args.scenario, args.speeds, args.directions,
                             [p for text in args.paths for p in text.split(',') if p],
                             args.laws, args.time_limit)
    except (ScenarioError, ParameterError) as exc:
        print('feasibility_sweep: %s' % str(exc).splitlines()[0], file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    verdicts = run_sweep(cfgs)
    text, counts = report(verdicts, args.deadline)
    print(text)
    print('feasibility_sweep: %.1f s wall' % (time.perf_counter() - t0))
    return 0 if counts['false alarm'] == counts['missed'] == counts['late'] == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
