"""
Benchmarks as ``name: value unit`` lines (``make bench``); numbers, not assertions.

batch: the in-process closed loop on ``paper_straight`` (best of three runs).
"""

import argparse
import sys
import time

from mission_tools.batch import run_batch
from mission_tools.mission import load_config


def bench_batch(scenario: str = 'paper_straight', repeats: int = 3) -> dict[str, float]:
    """Time the in-process runner; return simulated seconds per wall second and us per step."""
    cfg = load_config(scenario)
    best = float('inf')
    ts = None
    for _ in range(repeats):
        t0 = time.perf_counter()
        ts = run_batch(cfg)
        best = min(best, time.perf_counter() - t0)
    assert ts is not None
    return {'batch_real_time_factor': ts.end_time / best,
            'batch_step_us': best / len(ts) * 1e6}


def main(argv: list[str] | None = None) -> int:
    """Print the benchmarks selected on the command line (default: all available)."""
    ap = argparse.ArgumentParser(prog='bench')
    ap.add_argument('parts', nargs='*', default=['batch'])
    args = ap.parse_args(argv)
    if 'batch' in args.parts:
        r = bench_batch()
        print('batch_real_time_factor: %.0f x' % r['batch_real_time_factor'])
        print('batch_step_us: %.1f us' % r['batch_step_us'])
    return 0


if __name__ == '__main__':
    sys.exit(main())
