"""
Hash the results of the in-process runners, for re-layouts that must leave them bit for bit.

A developer tool, not part of the product: run it before and after a change and compare the
lines. Each line is ``RUNNER SCENARIO COLUMN sha256`` of the column's float64 bytes, then the
end time, completion and reason of the run, so a change of one bit anywhere shows.

    scripts/with_env.sh python tools/result_hashes.py > before.txt
    ... the change ...
    scripts/with_env.sh python tools/result_hashes.py | diff before.txt -
"""

import argparse
import dataclasses
import hashlib
import sys

import numpy as np

SCENARIOS = ('paper_straight', 'paper_curved', 'cross_current', 'hard_start',
             'paper_straight_sea', 'strong_current', 'unstable_plant', 'paper_literal_current')
FLEET_SCENARIOS = ('paper_straight', 'paper_curved')


def digest(a) -> str:
    """Return the sha256 of an array's float64 bytes."""
    return hashlib.sha256(np.ascontiguousarray(np.asarray(a, dtype=np.float64)).tobytes()
                          ).hexdigest()[:20]


def lines(runner: str, name: str, ts) -> list[str]:
    """Return one line a column and one for the end of a run."""
    out = ['%s %s %s %s' % (runner, name, c, digest(ts.data[c])) for c in sorted(ts.data)]
    out.append('%s %s end %r %s %s %r'
               % (runner, name, float(ts.end_time), ts.complete, ts.reason_kind, ts.reason))
    return out


def fleet_configs(load_config, name: str) -> list:
    """Return four runs of ``name`` that differ in their per-run fields."""
    base = load_config(name)
    cfgs = []
    for k, (speed, direction, delta) in enumerate(((0.0, 0.0, 6.5), (0.2, 90.0, 5.0),
                                                   (0.3, 200.0, 8.0), (0.1, 300.0, 6.5))):
        ship = dataclasses.replace(base.ship, current_speed=speed,
                                   current_direction_deg=direction, y0=base.ship.y0 + k)
        guidance = dataclasses.replace(base.guidance, delta=delta)
        cfgs.append(dataclasses.replace(base, ship=ship, guidance=guidance))
    return cfgs


def main(argv=None) -> int:
    """Print the hashes."""
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--time-limit', type=float, default=None,
                   help="sim-time limit of every run [s] (default: the scenario's own)")
    p.add_argument('--no-compiled', action='store_true', help='leave out the compiled fleet')
    args = p.parse_args(argv)
    from ship_mission.closed_loop import run_batch
    from ship_mission.fleet import run_fleet
    from ship_mission.suite_config import load_config
    out = []
    for name in SCENARIOS:
        out += lines('batch', name, run_batch(load_config(name), time_limit=args.time_limit))
    for name in FLEET_SCENARIOS:
        cfgs = fleet_configs(load_config, name)
        for j, ts in enumerate(run_fleet(cfgs, time_limit=args.time_limit)):
            out += lines('fleet', '%s/%d' % (name, j), ts)
        if not args.no_compiled:
            from ship_mission.compiled_fleet import available, run_fleet_compiled
            if available():
                for j, ts in enumerate(run_fleet_compiled(cfgs, time_limit=args.time_limit)):
                    out += lines('compiled', '%s/%d' % (name, j), ts)
    print('\n'.join(out))
    print('rclpy imported: %s' % ('rclpy' in sys.modules), file=sys.stderr)
    return 0


if __name__ == '__main__':
    sys.exit(main())
