"""
Metrics, figures and guidance replay of mission bags.

``ros2 run mission_tools analyze_bag BAG [BAG ...] [--json FILE] [--plot DIR] [--replay]``
prints the metrics of each mission bag (time to complete, cross-track error overall, per leg
and after the first approach, settling after switches, heading error, rudder effort, speed,
crab angle), writes them as JSON with ``--json``, draws the paper's figures (overlaid when
several bags are given) with ``--plot``, and with ``--replay`` re-runs the guidance and
autopilot cores on the recorded odometry and reports the largest differences from the recorded
commands. A bag that cannot be read gives one line on stderr and exit code 2.
"""

import argparse
import json
import math
import os
import sys

from mission_tools.bag_io import BagError, closed_cleanly
from mission_tools.bag_series import load_series, replay_guidance
from mission_tools.metrics import compute_metrics, format_metrics, jsonable as _jsonable


def main(argv: list[str] | None = None) -> int:
    """Command line: metrics, JSON, plots and replay of mission bags."""
    ap = argparse.ArgumentParser(prog='analyze_bag', description=__doc__.splitlines()[1])
    ap.add_argument('bags', nargs='+', help='bag folders (or .mcap files)')
    ap.add_argument('--json', help='write the metrics to this file')
    ap.add_argument('--plot', help='write the figures (PNG) into this folder')
    ap.add_argument('--replay', action='store_true',
                    help='re-run the cores on the recorded /odom and compare the commands')
    args = ap.parse_args(argv)
    results = {}
    loaded = []
    try:
        for path in args.bags:
            bs = load_series(path)
            loaded.append(bs)
            delta_max = bs.config.autopilot.delta_max if bs.config else math.radians(35.0)
            m = compute_metrics(bs.series, delta_max=delta_max)
            m['closed_cleanly'] = closed_cleanly(bs.bag)
            if args.replay:
                m['replay'] = replay_guidance(bs)
            name = bs.series.meta['scenario']
            key = name if name not in results else '%s (%s)' % (name, path)
            results[key] = m
            print('== %s: %s' % (key, path))
            if not m['closed_cleanly']:
                print('  WARNING: the bag was not closed cleanly (%s); read up to its last '
                      'complete chunk' % (bs.bag.problem or 'metadata says so'))
            replay = m.pop('replay', None)
            print(format_metrics(m))
            if replay is not None:
                m['replay'] = replay
                print('  replay: heading_ref max |diff| %.3g rad, rudder_cmd max |diff| '
                      '%.3g rad over %d samples'
                      % (replay['heading_ref_max_abs_diff_rad'],
                         replay['rudder_cmd_max_abs_diff_rad'], replay['samples_compared']))
    except BagError as exc:
        print('analyze_bag: %s' % exc, file=sys.stderr)
        return 2
    try:
        if args.json:
            os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
            with open(args.json, 'w', encoding='utf-8') as f:
                json.dump(_jsonable(results), f, indent=2, sort_keys=True)
            print('metrics written to %s' % args.json)
        if args.plot:
            from mission_tools.plots import draw_figures
            for p in draw_figures(loaded, args.plot):
                print('figure written to %s' % p)
    except OSError as exc:
        print('analyze_bag: cannot write output: %s' % exc, file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
