"""
Benchmarks as ``name: value unit`` lines (``make bench``, ``scripts/bench.sh [PARTS]``).

A developer tool, run from the source tree with the suite installed and sourced; numbers, not
assertions. The figures of earlier commits beside them come from :mod:`previous` (this folder:
each commit taken from the git history into a temporary folder, left out where there is none).

batch: the in-process closed loop on ``paper_straight`` (best of three runs), CPU time per
control step, alternated with the same measurement of the code at commit
``previous.PREVIOUS['batch']`` (the release the single ship is compared with).
fleet: :func:`ship_mission.fleet.run_fleet` (mission checks on) on batches of 16 to 4096
variations of ``paper_straight`` for 60 s of sim time: ship control steps per CPU second per
batch size, beside the same figure of the code before this laboratory work
(``previous.PREVIOUS['fleet']``); then the
compiled fleet (:mod:`ship_mission.compiled_fleet`, JAX) on the same batches: steps per CPU
and per wall second after a first call, that first call (compile or disk-cache load) and a
compile without the disk cache.
suite: ``paper_straight`` in lockstep through the four node processes over DDS; a probe node
in this process timestamps each /odom and the /rudder_cmd that answers it (wall clock), and
reads each node's memory and CPU time before stopping them.
campaign: a 256-run campaign of ``paper_straight`` variations (initial heading, offset, current
speed and direction) on a local Dask cluster, one worker per core; the cluster's start-up is
timed apart from the runs, with the compiled fleet when JAX is installed (``campaign_*``) and
with the numpy fleet (``campaign_numpy_*``); beside them the same campaign of
``previous.PREVIOUS['campaign']``.
``campaign_large``: a 4096-run grid (8 x 8 x 8 x 8) with a 300 s time limit.
``campaign_against`` (not in the default parts): both grids here and at
``previous.PREVIOUS['campaign_against']`` (before the batched KPIs), alternated, best of 2
rounds, with the load.
wake: the cost of one rclpy publish of a Float64 (no subscriber) in a tight loop and after the
process slept 0.1 ms and 1 ms, as each lockstep node does between two messages: on a virtual
machine whose idle vCPUs halt, the cold call costs many times the hot one, and that, once per
callback, can bound the suite's speed (docs/benchmarks.md).
bag: a bag of a 1000 s mission (the in-process run of ``no_current``, 10 Hz, every suite topic
but /diagnostics) written with the suite's writer, then read and analysed (metrics) back.
"""

import argparse
import os
import sys
import time
from typing import Any

import previous
from ship_mission.closed_loop import run_batch
from ship_mission.suite_config import load_config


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


#: The compiled fleet on the same batches as previous.FLEET_CODE: the first call of each size (the
#: compile, or its load from JAX's disk cache) timed apart; argv[2] == 'cold': no disk cache.
_COMPILED_FLEET_CODE = """
import json, os, sys, time
if sys.argv[2] == 'cold':
    os.environ['SHIP_JAX_CACHE'] = ''
from ship_mission.compiled_fleet import run_fleet_compiled
from ship_mission.suite_config import load_config
out = {}
for n in [int(v) for v in sys.argv[1].split(',')]:
    cfgs = [load_config('paper_straight', {'ship_sim': {
        'psi0_deg': float(10 * (i % 9)), 'y0': float(i % 7), 'current_speed': 0.05 * (i % 5),
        'current_direction_deg': float(30 * (i % 4))}}) for i in range(n)]
    t0 = time.perf_counter()
    run_fleet_compiled(cfgs, columns=('t', 'x', 'y', 'psi'), time_limit=60.0)
    first = time.perf_counter() - t0
    c0, t0 = time.process_time(), time.perf_counter()
    series = run_fleet_compiled(cfgs, columns=('t', 'x', 'y', 'psi'), time_limit=60.0)
    cpu, wall = time.process_time() - c0, time.perf_counter() - t0
    steps = sum(len(ts) for ts in series)
    out[str(n)] = [steps / cpu, steps / wall, first]
print(json.dumps(out))
"""

FLEET_SIZES = (16, 64, 256, 1024, 4096)


def bench_fleet(sizes: tuple[int, ...] = FLEET_SIZES) -> dict[str, float]:
    """Ship control steps per CPU second of run_fleet per batch size (a process of its own)."""
    return {'fleet_%d_ship_steps_per_cpu_s' % int(n): v
            for n, v in previous.run_in(None, previous.FLEET_CODE,
                                        ','.join(str(n) for n in sizes)).items()}


def bench_compiled_fleet(sizes: tuple[int, ...] = FLEET_SIZES) -> dict[str, float]:
    """
    Measure the compiled fleet's ship control steps per CPU and wall second per batch size.

    Also the first call of each size (compile or disk-cache load) and, in a process without
    the disk cache, the compile of the 256-run batch. Nothing when JAX is not installed.
    """
    from ship_mission.compiled_fleet import available
    if not available():
        print('bench: fleet: jax is not installed: no compiled fleet figures', file=sys.stderr)
        return {}
    out = {}
    warm = previous.run_in(None, _COMPILED_FLEET_CODE, ','.join(str(n) for n in sizes), 'warm')
    for n, (per_cpu, per_wall, first) in warm.items():
        out['compiled_fleet_%d_ship_steps_per_cpu_s' % int(n)] = per_cpu
        out['compiled_fleet_%d_ship_steps_per_s' % int(n)] = per_wall
        out['compiled_fleet_%d_first_call_s' % int(n)] = first
    cold = previous.run_in(None, _COMPILED_FLEET_CODE, '256', 'cold')['256']
    out['compiled_fleet_256_compile_s'] = cold[2]
    return out


def _probe_node(name: str) -> tuple[dict[str, str], str, Any, Any]:
    """
    Claim a domain, take the nodes' DDS set-up, and start a probe node in this process.

    :returns: (the environment for the nodes, their log folder, the probe's context, the node);
        :func:`_close_probe` ends it
    """
    import tempfile

    import rclpy
    from rclpy.node import Node
    from rclpy.signals import SignalHandlerOptions

    from ship_bringup import processes
    from ship_common.domains import claim_domain_id

    log_dir = tempfile.mkdtemp(prefix='vf-bench-')
    env = processes.local_dds_env(claim_domain_id(), log_dir)
    processes.adopt_dds_env(env)   # the probe joins the nodes' DDS set-up
    ctx = rclpy.Context()
    rclpy.init(args=[], context=ctx, signal_handler_options=SignalHandlerOptions.NO)
    return env, log_dir, ctx, Node(name, context=ctx)


def _close_probe(ctx: Any, node: Any) -> None:
    """Destroy the probe node of :func:`_probe_node` and shut its context down."""
    import rclpy
    node.destroy_node()
    rclpy.try_shutdown(context=ctx)


class BenchError(Exception):
    """A benchmark part could not measure (a child died, a deadline passed): say why."""


#: Wall time [s] the suite part waits for the first state (the graph coming up).
SUITE_STARTUP_DEADLINE = 120.0


def _spin_until(ex: Any, cond: Any, children: list, deadline: float, what: str) -> None:
    """
    Spin ``ex`` until ``cond()``; raise BenchError when a child dies or ``deadline`` passes.

    ``deadline``: monotonic wall time [s]; ``what``: the awaited event, for the message.
    """
    while not cond():
        dead = [c for c in children if c.proc.poll() is not None]
        if dead:
            raise BenchError('%s exited with code %s while waiting for %s; last output:\n%s'
                             % (dead[0].name, dead[0].proc.returncode, what, dead[0].tail()))
        if time.monotonic() > deadline:
            raise BenchError('no %s before the deadline' % what)
        ex.spin_once(timeout_sec=0.1)


def bench_suite(scenario: str = 'paper_straight', time_limit: float = 2000.0,
                clock_publish_period: float | None = None) -> dict:
    """
    Run the suite in lockstep and measure steps/s, real-time factor, latency, memory.

    :param clock_publish_period: the sim's /clock period [s] (None: its default; 0 gives the
        /clock with every state the suite had before it judged ages from stamps)
    """
    import numpy as np
    import psutil
    import rclpy
    from nav_msgs.msg import Odometry
    from std_msgs.msg import Bool, Float64

    from ship_bringup import processes
    from ship_mission.suite_config import SUITE_NODES
    from ship_bringup.run_mission import node_command
    from ship_common.registry import STOP_ORDER
    from ship_ros.node_support import LATCHED

    cfg = load_config(scenario)
    env, log_dir, ctx, node = _probe_node('bench_probe')
    odom_rx: list[float] = []
    cmd_rx: list[float] = []
    state = {'done': False, 't': 0.0}

    def on_odom(msg: Odometry) -> None:
        odom_rx.append(time.perf_counter())
        state['t'] = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9

    node.create_subscription(Odometry, '/odom', on_odom, 100)
    node.create_subscription(Float64, '/rudder_cmd', lambda m: cmd_rx.append(time.perf_counter()),
                             100)
    node.create_subscription(Bool, '/mission_complete',
                             lambda m: state.__setitem__('done', state['done'] or m.data),
                             LATCHED)
    ex = rclpy.executors.SingleThreadedExecutor(context=ctx)
    ex.add_node(node)
    children = []
    sim_params = {'lockstep_min_subscribers': '4'}
    if clock_publish_period is not None:
        sim_params['clock_publish_period'] = repr(float(clock_publish_period))
    try:
        for name in SUITE_NODES:
            children.append(processes.start(name, node_command(
                name, cfg.path, sim_params), env, log_dir))
        t0 = time.monotonic()
        _spin_until(ex, lambda: bool(odom_rx), children, t0 + SUITE_STARTUP_DEADLINE,
                    'first state')
        # Lockstep runs far faster than real time; real time plus the start-up is the hang's
        # deadline, not a measurement.
        _spin_until(ex, lambda: state['done'] or state['t'] >= time_limit, children,
                    time.monotonic() + time_limit + SUITE_STARTUP_DEADLINE,
                    'end of the mission')
        wall = odom_rx[-1] - odom_rx[0]
        procs = {c.name: psutil.Process(c.proc.pid) for c in children}
        mem = {n: p.memory_info().rss / 2 ** 20 for n, p in procs.items()}
        cpu = {n: sum(p.cpu_times()[:2]) for n, p in procs.items()}
    finally:
        processes.stop(sorted(children, key=lambda c: STOP_ORDER.index(c.name)))
        ex.shutdown()
        _close_probe(ctx, node)
    steps = len(odom_rx) - 1
    lat = []
    j = 0
    for t in odom_rx:
        while j < len(cmd_rx) and cmd_rx[j] < t:
            j += 1
        if j < len(cmd_rx):
            lat.append(cmd_rx[j] - t)
    # Leave out the start: before the chain is matched the sim may republish its first state
    # after lockstep_timeout (2 s), which is start-up, not latency. Count from the state the
    # first command answered (the last one sent before it), then skip 10 more.
    first = max((i for i, t in enumerate(odom_rx) if cmd_rx and t < cmd_rx[0]), default=0)
    lat_ms = np.array(lat[first + 10:]) * 1e3
    if os.environ.get('VF_BENCH_DEBUG'):
        worst = np.argsort(lat_ms)[-10:]
        print('worst latencies (step, ms):', [(int(i), round(float(lat_ms[i]), 1)) for i in worst])
        gaps = np.diff(odom_rx) * 1e3
        print('worst step gaps (step, ms):', [(int(i), round(float(gaps[i]), 1))
                                              for i in np.argsort(gaps)[-10:]])
        print('odom', len(odom_rx), 'cmd', len(cmd_rx))
    out = {'suite_steps_per_s': steps / wall, 'suite_real_time_factor': state['t'] / wall,
           'suite_latency_p50_ms': float(np.percentile(lat_ms, 50)),
           'suite_latency_p99_ms': float(np.percentile(lat_ms, 99)),
           'suite_sim_time_s': state['t'], 'suite_wall_s': wall}
    for n in mem:
        out['suite_rss_%s_mb' % n] = mem[n]
        out['suite_cpu_%s_s' % n] = cpu[n]
    return out


def bench_wake(repeats: int = 3000) -> dict[str, float]:
    """Time ``publish`` of a Float64 hot, and after sleeping 0.1 ms and 1 ms [us per call]."""
    from std_msgs.msg import Float64

    _, _, ctx, node = _probe_node('bench_wake')
    out = {}
    try:
        pub = node.create_publisher(Float64, '/bench_wake', 10)
        msg = Float64(data=1.0)
        for name, sleep_s in (('hot', 0.0), ('after_100us', 1e-4), ('after_1ms', 1e-3)):
            total = 0.0
            for _ in range(repeats):
                if sleep_s:
                    time.sleep(sleep_s)
                t0 = time.perf_counter()
                pub.publish(msg)
                total += time.perf_counter() - t0
            out['wake_publish_%s_us' % name] = total / repeats * 1e6
    finally:
        _close_probe(ctx, node)
    return out


def bench_bag(scenario: str = 'no_current') -> dict[str, float]:
    """Write a 1000 s mission's bag with BagWriter, then time load_series + compute_metrics."""
    import math
    import tempfile

    from rclpy.serialization import serialize_message

    from ship_bags.bag_recorder import scenario_record
    from ship_bags.bag_writer import BagWriter, qos_dict
    from ship_lab.replay import load_series
    from ship_lab.series_to_bag import series_messages, TOPIC_TYPES
    from ship_mission.metrics import compute_metrics
    from ship_mission.scenario_values import scenario_values
    from ship_common.registry import topic as topic_spec
    from ship_common.timeutil import seconds_to_ns

    cfg = load_config(scenario)
    ts = run_batch(cfg, time_limit=1000.0)
    folder = os.path.join(tempfile.mkdtemp(prefix='vf-bench-bag-'), 'bench')
    record, custom = scenario_record(cfg.path, scenario_values(cfg.path))
    t0 = time.perf_counter()
    w = BagWriter(folder, custom, record)
    for t, ty in TOPIC_TYPES.items():
        w.add_topic(t, ty, [qos_dict('reliable', 'transient_local' if topic_spec(t).latched
                                     else 'volatile')])
    t_s = ts.data['t']
    for i, topic, msg in series_messages(ts, cfg):
        w.write(topic, seconds_to_ns(float(t_s[max(i, 0)])), serialize_message(msg))
    w.close()
    write_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    bs = load_series(folder)
    compute_metrics(bs.series)
    analyze_s = time.perf_counter() - t0
    n_odom = len(bs.series)
    assert math.isclose(bs.series.end_time, ts.end_time)
    return {'bag_write_s': write_s, 'bag_analyze_s': analyze_s,
            'bag_odom_messages': float(n_odom),
            'bag_analyze_s_per_10k_odom': analyze_s / n_odom * 1e4,
            'bag_size_mb': os.path.getsize(os.path.join(folder, 'bench_0.mcap')) / 2 ** 20}


#: The bench campaign: 4 x 4 x 4 x 4 = 256 variations of paper_straight.
BENCH_CAMPAIGN = {'base': 'paper_straight', 'sampling': 'grid', 'axes': {
    'psi0_deg': [0.0, 26.0, 60.0, 90.0], 'y0': [0.0, 10.0, 20.0, 30.0],
    'current_speed': [0.0, 0.1, 0.2, 0.4], 'current_direction_deg': [-30.0, 0.0, 30.0, 60.0]}}


#: The large bench campaign: 8 x 8 x 8 x 8 = 4096 variations of paper_straight, 300 s each.
LARGE_CAMPAIGN = {'base': 'paper_straight', 'sampling': 'grid', 'time_limit': 300.0, 'axes': {
    'psi0_deg': [0.0, 13.0, 26.0, 40.0, 60.0, 75.0, 90.0, 120.0],
    'y0': [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0],
    'current_speed': [0.0, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.4],
    'current_direction_deg': [-60.0, -30.0, 0.0, 30.0, 60.0, 90.0, 120.0, 180.0]}}


def bench_campaign(spec: dict | None = None, engine: str = 'auto') -> dict[str, float]:
    """
    Run the bench campaign on a local cluster; return runs and control steps per second.

    :param engine: the campaign's fleet (:data:`ship_lab.campaign.ENGINES`; ``auto`` is the
        compiled one when JAX is installed)
    """
    from distributed import Client

    from ship_lab.campaign import (expand_spec, pick_engine, run_campaign, start_local_cluster,
                                   warm_up_workers)
    base, runs, opts = expand_spec(spec or BENCH_CAMPAIGN)
    opts['engine'] = engine
    t0 = time.perf_counter()
    cluster = start_local_cluster()
    try:
        with Client(cluster) as client:
            workers = len(client.scheduler_info()['workers'])
            warm_up_workers(client, pick_engine(engine)[0])
            start_s = time.perf_counter() - t0
            rows, stats = run_campaign(client, base, runs, opts, progress=False)
    finally:
        cluster.close()
    outcomes = {r['outcome'] for r in rows}
    if len(rows) != len(runs):
        raise RuntimeError('bench campaign: %d of %d runs came back' % (len(rows), len(runs)))
    return {'campaign_compiled': float(stats.get('engine') == 'compiled'),
            'campaign_runs_per_s': stats['runs_per_s'],
            'campaign_steps_per_s': stats['steps_per_s'],
            'campaign_steps_per_cpu_s': stats['steps_per_cpu_s'],
            'campaign_wall_s': stats['wall_s'], 'campaign_cluster_start_s': start_s,
            'campaign_workers': float(workers), 'campaign_runs': stats['runs'],
            'campaign_steps': stats['steps'], 'campaign_outcome_kinds': float(len(outcomes))}


UNITS = {'_us': 'us', 'runs_per_s': 'runs/s', 'steps_per_s': 'steps/s',
         'steps_per_cpu_s': 'steps/CPU s',
         'real_time_factor': 'x', 'ms': 'ms', 'mb': 'MiB', '_s': 's'}


def _unit(name: str) -> str:
    if name.endswith('_messages'):
        return 'messages'
    if name.rsplit('campaign_', 1)[-1] in ('workers', 'runs', 'steps', 'outcome_kinds',
                                           'compiled'):
        return ''
    if name.endswith('_per_10k_odom'):
        return 's'
    for suffix, unit in sorted(UNITS.items(), key=lambda kv: -len(kv[0])):
        if name.endswith(suffix):
            return unit
    return ''


def main(argv: list[str] | None = None) -> int:
    """Print the benchmarks selected on the command line (default: all available)."""
    ap = argparse.ArgumentParser(prog='bench')
    ap.add_argument('parts', nargs='*', default=['batch', 'fleet', 'campaign', 'campaign_large',
                                                 'suite', 'wake', 'bag'])
    ap.add_argument('--clock-publish-period', type=float, default=None, metavar='S',
                    help="suite: the sim's /clock period [s] (default: the sim's; 0 = every "
                    "state). VF_EXECUTOR=rclpy runs the nodes in rclpy's executor")
    args = ap.parse_args(argv)
    if 'batch' in args.parts:
        r = bench_batch()
        print('batch_real_time_factor: %.0f x' % r['batch_real_time_factor'])
        print('batch_step_us: %.1f us' % r['batch_step_us'])
        for name, value in previous.bench_batch_against().items():
            print('%s: %.1f us' % (name, value))
    if 'fleet' in args.parts:
        for name, value in {**bench_fleet(), **previous.fleet_previous(FLEET_SIZES)}.items():
            print('%s: %.0f steps/CPU s' % (name, value))
        for name, value in bench_compiled_fleet().items():
            print('%s: %.1f %s' % (name, value, _unit(name)))
    if 'campaign' in args.parts:
        for name, value in bench_campaign().items():
            print('%s: %.1f %s' % (name, value, _unit(name)))
        for name, value in bench_campaign(engine='numpy').items():
            name = name.replace('campaign_', 'campaign_numpy_', 1)
            print('%s: %.1f %s' % (name, value, _unit(name)))
        for name, value in previous.bench_campaign_previous().items():
            print('%s: %.1f %s' % (name, value, _unit(name.rsplit('_', 1)[0])))
    if 'campaign_against' in args.parts:
        for name, value in previous.bench_campaign_against().items():
            unit = '' if name.endswith('_load') else _unit(name)
            print('%s: %.1f %s' % (name, value, unit))
    if 'campaign_large' in args.parts:
        for name, value in bench_campaign(LARGE_CAMPAIGN).items():
            name = name.replace('campaign_', 'campaign_large_', 1)
            print('%s: %.1f %s' % (name, value, _unit(name)))
    if 'bag' in args.parts:
        for name, value in bench_bag().items():
            print('%s: %.3f %s' % (name, value, _unit(name)))
    if 'wake' in args.parts:
        for name, value in bench_wake().items():
            print('%s: %.1f %s' % (name, value, _unit(name)))
    if 'suite' in args.parts:
        try:
            suite = bench_suite(clock_publish_period=args.clock_publish_period)
        except BenchError as exc:
            print('bench: suite: %s' % exc, file=sys.stderr)
            return 1
        for name, value in suite.items():
            print('%s: %.2f %s' % (name, value, _unit(name)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
