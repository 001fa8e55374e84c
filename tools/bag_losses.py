"""
Count bag losses: run a mission N times over DDS, read each bag back, judge what it says.

``scripts/bag_losses.sh N [--scenario short_two_legs] [--loaded 0.5] [--busy 2] [--out DIR]``
(``tools/bag_losses.py --runs N ...``: a developer tool, run from the source tree with the
suite installed and sourced) runs ``run_mission`` N times (the share ``--loaded`` of them with
``--busy`` busy loops on the machine, alternating), and checks every bag against the
in-process runner (:func:`ship_mission.closed_loop.run_batch`) and against itself:

* the states: the bag's /odom stamps start with every state the runner has, in order;
* the answers: every state has exactly one message (at its log time) on each per-step answer
  topic (:func:`ship_common.registry.answer_topics`), and on each step topic but at the last.

Each bag is then ``complete`` (nothing lacking, ``placement: exact``), ``named`` (something
lacking and the bag says ``placement: inexact`` with each lacking topic in its report),
``silent`` (something lacking and the bag does not say so, or not for that topic),
``false alarm`` (nothing lacking but ``inexact``) or ``run failed`` (run_mission did not exit 0
or left no bag). Prints one line per run and the counts; exit 0 only when no bag is silent
and every run succeeded.
"""

import argparse
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter

from ship_bags.bag_format import BagError
from ship_bags.bag_reader import read_bag
from ship_bringup import processes
from ship_common.registry import answer_topics, step_topics
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config

KINDS = ('complete', 'named', 'silent', 'false alarm', 'run failed')


def expected_stamps_ns(scenario: str) -> list[int]:
    """Return the stamps [ns] of the states the in-process runner steps through."""
    ts = run_batch(load_config(scenario))
    return [int(round(float(t) * 1e9)) for t in ts.data['t']]


def lacking(bag_path: str, want_ns: list[int]) -> dict[str, str]:
    """Return {topic: what is wrong} for a bag (empty when it has everything)."""
    bag = read_bag(bag_path)
    states = sorted(log for log, _ in bag.of('/odom'))
    out = {}
    if states[:len(want_ns)] != want_ns:
        have = set(states)
        gone = [s for s in want_ns if s not in have]
        out['/odom'] = ('%d of %d states missing (t = %.1f-%.1f s)'
                        % (len(gone), len(want_ns), gone[0] * 1e-9, gone[-1] * 1e-9)
                        if gone else 'states out of order or extra among the first %d'
                        % len(want_ns))
    for topic in (*answer_topics(), *step_topics()):
        counts = Counter(log for log, _ in bag.of(topic))
        want = states if topic not in step_topics() else states[:-1]
        bad = [s for s in want if counts[s] != 1]
        if bad:
            out[topic] = '%d states without exactly one (t = %.1f-%.1f s)' % (
                len(bad), bad[0] * 1e-9, bad[-1] * 1e-9)
    return out


def placement_of(bag_path: str) -> tuple[str, dict]:
    """Return (placement, report) from the bag's metadata.yaml custom_data."""
    import yaml
    with open(os.path.join(bag_path, 'metadata.yaml'), encoding='utf-8') as f:
        custom = yaml.safe_load(f)['rosbag2_bagfile_information'].get('custom_data') or {}
    return custom.get('placement', ''), json.loads(custom.get('placement_report') or '{}')


def named_in(report: dict, topic: str) -> bool:
    """Return True when the placement report names ``topic`` (or, for /odom, lost states)."""
    for key in ('lost', 'missing', 'extra', 'uncertain', 'lost_before_first'):
        if topic in (report.get(key) or {}):
            return True
    return topic == '/odom' and bool(report.get('holes_ns') or report.get('recovered_from_clock'))


def judge(bag_path: str, want_ns: list[int]) -> tuple[str, str]:
    """Return (kind, detail) of one bag."""
    try:
        wrong = lacking(bag_path, want_ns)
        placement, report = placement_of(bag_path)
    except (BagError, OSError, KeyError, ValueError) as exc:
        return 'run failed', 'bag unreadable: %s' % exc
    if not wrong:
        if placement == 'exact':
            return 'complete', ''
        return 'false alarm', 'inexact, report %s' % json.dumps(report, sort_keys=True)
    detail = '; '.join('%s %s' % kv for kv in sorted(wrong.items()))
    if placement == 'inexact' and all(named_in(report, t) for t in wrong):
        return 'named', detail
    return 'silent', '%s (bag says %s)' % (detail, placement or 'nothing')


def busy_loops(n: int) -> list[subprocess.Popen]:
    """Start ``n`` busy loops (other users of the machine); stop them with :func:`stop_all`."""
    return [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(n)]


def stop_all(procs: list[subprocess.Popen]) -> None:
    """End the given processes (by their own handles) and reap them."""
    for p in procs:
        if p.poll() is None:
            p.kill()
    for p in procs:
        p.wait()


def main(argv: list[str] | None = None) -> int:
    """Command line: run, judge, count."""
    ap = argparse.ArgumentParser(prog='bag_losses', description=__doc__.splitlines()[1])
    ap.add_argument('--runs', type=int, default=10, help='missions to run (1-10000)')
    ap.add_argument('--scenario', default='short_two_legs', help='scenario name or file')
    ap.add_argument('--loaded', type=float, default=0.5,
                    help='share of the runs with busy loops beside them (0-1)')
    ap.add_argument('--busy', type=int, default=2, help='busy loops in a loaded run (0-16)')
    ap.add_argument('--out', default=None, help='folder for the bags and logs (default: a '
                    'temporary one; bags that are not complete are kept there)')
    args = ap.parse_args(argv)
    # Ended by SIGINT or SIGTERM (also when started with SIGINT ignored): the busy loops and
    # the running mission are stopped on the way out.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    signal.signal(signal.SIGTERM, _terminate)
    try:
        return _main(args)
    except KeyboardInterrupt:
        print('bag_losses: interrupted', file=sys.stderr)
        return 130


def _terminate(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def _main(args: argparse.Namespace) -> int:
    """Run, judge and count (the parsed arguments)."""
    if not 1 <= args.runs <= 10000 or not 0.0 <= args.loaded <= 1.0 \
            or not 0 <= args.busy <= 16:
        print('bag_losses: --runs must be 1-10000, --loaded 0-1, --busy 0-16', file=sys.stderr)
        return 2
    try:
        want = expected_stamps_ns(args.scenario)
        exe = processes.executable('ship_bringup', 'run_mission')
    except Exception as exc:     # a scenario that does not load, an install without the tool
        print('bag_losses: %s' % str(exc).splitlines()[0], file=sys.stderr)
        return 2
    out = args.out or tempfile.mkdtemp(prefix='vf-bag-losses-')
    os.makedirs(out, exist_ok=True)
    n_loaded = int(round(args.runs * args.loaded))
    counts = Counter()
    print('bag_losses: %d runs of %s (%d with %d busy loops), %d states each; bags in %s'
          % (args.runs, args.scenario, n_loaded, args.busy, len(want), out), flush=True)
    for i in range(args.runs):
        # Spread the loaded runs evenly among the others.
        loaded = n_loaded > 0 and (i * n_loaded) // args.runs != ((i + 1) * n_loaded) // args.runs
        bag = os.path.join(out, 'run-%03d' % (i + 1))
        log_dir = bag + '-logs'
        hogs = busy_loops(args.busy) if loaded else []
        t0 = time.monotonic()
        mission = subprocess.Popen([exe, '--scenario', args.scenario, '--bag', bag,
                                    '--log-dir', log_dir, '--quiet'],
                                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            rc = mission.wait()
        finally:
            if mission.poll() is None:
                mission.send_signal(signal.SIGINT)    # run_mission stops its nodes in order
                mission.wait()
            stop_all(hogs)
        wall = time.monotonic() - t0
        if rc != 0 or not os.path.isdir(bag):
            kind, detail = 'run failed', 'run_mission exit %d (logs %s)' % (rc, log_dir)
        else:
            kind, detail = judge(bag, want)
        counts[kind] += 1
        print('run %d/%d%s: %s in %.1f s%s' % (i + 1, args.runs, ' (loaded)' if loaded else '',
                                               kind, wall, ': ' + detail if detail else ''),
              flush=True)
        if kind == 'complete' and not args.out:
            shutil.rmtree(bag, ignore_errors=True)
            shutil.rmtree(log_dir, ignore_errors=True)
    print('bag_losses: %s' % ', '.join('%s %d' % (k, counts[k]) for k in KINDS))
    return 0 if counts['silent'] == 0 and counts['run failed'] == 0 else 1


if __name__ == '__main__':
    sys.exit(main())
