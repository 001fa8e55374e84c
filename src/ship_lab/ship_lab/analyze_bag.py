"""
Metrics, figures and guidance replay of mission bags.

``ros2 run ship_lab analyze_bag BAG [BAG ...] [--scenario FILE] [--json FILE]
[--out DIR] [--replay]`` prints the metrics of each mission bag (time to complete,
cross-track error overall, per leg and after the first approach, settling after switches,
heading error, rudder effort, speed, crab angle), writes them as JSON with ``--json``, draws
the paper's figures (overlaid when several bags are given) into ``--out``, and with
``--replay`` re-runs the guidance and autopilot cores on the recorded odometry and reports
the largest differences from the recorded commands.

Any rosbag2 bag (MCAP or sqlite3, any recorder) with /odom serves; ``--scenario`` gives the
scenario of a bag that stores none (see :mod:`ship_lab.replay`). A metric the bag
cannot give is printed (and written) as missing with what it needs, never as a number. A bag
that cannot be read, or whose /odom is missing or undecodable, gives one line on stderr and
exit code 2; a ``--replay`` that the bag cannot serve, exit code 1 after the metrics.
"""

import argparse
import json
import os
import sys

from ship_bags.bag_format import BagError
from ship_bags.bag_reader import closed_cleanly
from ship_lab.replay import load_series, replay_guidance
from ship_common import cli
from ship_common.interrupts import interruptible
from ship_common.limits import RUDDER_STOP_RAD
from ship_common.params import ParameterError
from ship_common.scenario import ScenarioError
from ship_mission.metrics import (compute_metrics, format_metrics, jsonable as _jsonable,
                                  mark_missing)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser of analyze_bag."""
    ap = argparse.ArgumentParser(prog='analyze_bag', description=__doc__.splitlines()[1])
    ap.add_argument('bags', nargs='+', metavar='BAG', help='bag folders (or .mcap files)')
    cli.add_json(ap, 'the metrics')
    cli.add_out(ap, 'the figures (PNG)', default_text='none drawn', aliases=('--plot',))
    ap.add_argument('--replay', action='store_true',
                    help='re-run the cores on the recorded /odom and compare the commands')
    cli.add_scenario(ap, what='of bags that store none (it wins over a stored one)')
    return ap


@interruptible('analyze_bag')
def main(argv: list[str] | None = None) -> int:
    """Command line: metrics, JSON, plots and replay of mission bags."""
    args = build_parser().parse_args(argv)
    results = {}
    loaded = []
    status = 0
    try:
        for path in args.bags:
            bs = load_series(path, args.scenario)
            loaded.append(bs)
            delta_max = bs.config.autopilot.delta_max if bs.config else RUDDER_STOP_RAD
            m = mark_missing(compute_metrics(bs.series, delta_max=delta_max), bs.missing)
            m['closed_cleanly'] = closed_cleanly(bs.bag)
            if bs.sources.get('y_e', '/cross_track_error') != '/cross_track_error':
                m['y_e_source'] = bs.sources['y_e']
            name = bs.series.meta['scenario']
            key = name if name not in results else '%s (%s)' % (name, path)
            results[key] = m
            print('== %s: %s' % (key, path))
            if not m['closed_cleanly']:
                print('  WARNING: the bag was not closed cleanly (%s); read up to its last '
                      'complete chunk by the %s'
                      % (bs.bag.problem or 'metadata says so', bs.bag.reader))
            if bs.placement:
                lost = sorted((bs.placement.get('lost') or {}).items())
                print('  WARNING: the recorder lagged (placement inexact): lost %s; %d states '
                      'placed from /clock; unstamped topics left out in %s'
                      % (', '.join('%s %d' % kv for kv in lost) or 'nothing',
                         bs.placement.get('recovered_from_clock', 0),
                         ', '.join('t = %.1f-%.1f s' % (a * 1e-9, b * 1e-9)
                                   for a, b in bs.holes_ns()) or 'no interval'))
                for kind, topic, count, a, b in bs.gaps_ns():
                    what = ('lacks %s at' % topic if kind == 'missing'
                            else 'has two %s (a state lost) at' % topic)
                    print('  WARNING: the bag %s %d states between t = %.1f and %.1f s; '
                          'those samples are left out of the metrics'
                          % (what, count, a * 1e-9, b * 1e-9))
            print(format_metrics(m))
            if bs.placement:
                m['placement'] = bs.placement
            if args.replay:
                try:
                    replay = replay_guidance(bs)
                except BagError as exc:
                    m['replay'] = {'missing': str(exc)}
                    print('  replay: %s' % exc)
                    print('analyze_bag: %s: %s' % (path, exc), file=sys.stderr)
                    status = 1
                    continue
                m['replay'] = replay
                print('  replay: heading_ref max |diff| %.3g rad, rudder_cmd max |diff| '
                      '%.3g rad over %d samples'
                      % (replay['heading_ref_max_abs_diff_rad'],
                         replay['rudder_cmd_max_abs_diff_rad'], replay['samples_compared']))
                if 'stopped_at_s' in replay:
                    print('  replay stopped at t = %.1f s: the bag lacks data from there '
                          '(see the warnings above)' % replay['stopped_at_s'])
    except BagError as exc:
        print('analyze_bag: %s' % exc, file=sys.stderr)
        return 2
    except (ScenarioError, ParameterError, OSError) as exc:
        where = ('--scenario %s' % args.scenario if args.scenario
                 else 'the scenario stored in %s' % path)
        print('analyze_bag: %s: %s' % (where, str(exc).splitlines()[0]), file=sys.stderr)
        return 2
    try:
        if args.json:
            os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
            with open(args.json, 'w', encoding='utf-8') as f:
                json.dump(_jsonable(results), f, indent=2, sort_keys=True)
            print('metrics written to %s' % args.json)
        if args.out:
            from ship_lab.plots import draw_figures
            for p in draw_figures(loaded, args.out):
                print('figure written to %s' % p)
    except OSError as exc:
        print('analyze_bag: cannot write output: %s' % exc, file=sys.stderr)
        return 2
    return status


if __name__ == '__main__':
    sys.exit(main())
