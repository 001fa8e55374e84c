"""
Launch-free bring-up: ``ros2 run mission_tools run_mission --scenario paper_straight``.

Sets the DDS environment (LOCALHOST discovery, a free ROS_DOMAIN_ID, a log folder), starts the
four nodes as separate processes with the scenario file (and the bag recorder unless
``--no-bag``), waits for the graph, shows progress (sim time, leg, cross-track error) on one
updating line, and stops everything - SIGINT, then a deadline - when the mission completes, a
node dies, the sim-time limit passes, or on Ctrl-C. Exit status: 0 only on completion; 1 on
failure; 2 for a bad scenario or arguments; 130 on Ctrl-C. No process outlives it.
"""

import argparse
import math
import os
import signal
import sys
import tempfile
import time

from mission_tools import processes
from mission_tools.mission import load_config, SUITE_NODES
from ship_common.params import ParameterError
from ship_common.scenario import ScenarioError

NODE_EXES = {
    'ship_sim': ('ship_sim', 'ship_sim_node'),
    'waypoint_manager': ('waypoint_manager', 'waypoint_manager_node'),
    'vf_guidance': ('vf_guidance', 'guidance_node'),
    'heading_autopilot': ('heading_autopilot', 'autopilot_node'),
}
# Order of shutdown: stop the producer of time first, the recorder last (it flushes the bag).
STOP_ORDER = ('ship_sim', 'heading_autopilot', 'vf_guidance', 'waypoint_manager', 'recorder')


def node_command(node: str, scenario_path: str, sim_params: dict[str, str] | None = None
                 ) -> list[str]:
    """Command line of one suite node with the scenario file (and ship_sim's overrides)."""
    pkg, exe = NODE_EXES[node]
    cmd = [processes.executable(pkg, exe), '--ros-args', '--params-file', scenario_path]
    if node == 'ship_sim':
        for key, value in (sim_params or {}).items():
            cmd += ['-p', '%s:=%s' % (key, value)]
    return cmd


def recorder_command(bag: str, scenario_path: str) -> list[str]:
    """Command line of the bag recorder writing ``bag`` for the scenario file."""
    return [processes.executable('mission_tools', 'bag_recorder'), '--output', bag,
            '--scenario', scenario_path, '--ros-args', '-p', 'use_sim_time:=true']


def start_node(name: str, cmd: list[str], env: dict[str, str], log_dir: str,
               prefix: tuple[str, ...] = ()) -> processes.Child:
    """
    Start one suite process as run_mission does, optionally behind a command ``prefix``.

    ``prefix`` runs it elsewhere, e.g. ``('ip', 'netns', 'exec', 'ns_a')`` in a network
    namespace (test/test_across_hosts.py puts the nodes on two "computers" that way).
    """
    return processes.start(name, list(prefix) + cmd, env, log_dir)


class Interrupted(Exception):
    """SIGINT or SIGTERM reached the supervisor."""


def _raise_interrupt(signum: int, frame: object) -> None:
    raise Interrupted(signal.Signals(signum).name)


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Command-line interface."""
    ap = argparse.ArgumentParser(prog='run_mission', description=__doc__.splitlines()[1])
    ap.add_argument('--scenario', default='paper_straight',
                    help='scenario name (config/scenarios/NAME.yaml) or a YAML path')
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--real-time-factor', type=float, default=1.0,
                    help='realtime mode: sim seconds per wall second')
    ap.add_argument('--time-limit', type=float, default=None,
                    help="sim-time limit [s] (default: the scenario's mission.time_limit)")
    ap.add_argument('--bag', default=None, help='bag folder to record to (default: '
                    'bags/<scenario>-<time>)')
    ap.add_argument('--no-bag', action='store_true', help='do not record a bag')
    ap.add_argument('--log-dir', default=None, help="folder for the nodes' logs")
    ap.add_argument('--domain-id', type=int, default=None, help='ROS_DOMAIN_ID (default: a '
                    'free one)')
    ap.add_argument('--startup-timeout', type=float, default=30.0,
                    help='wall seconds to wait for the graph')
    ap.add_argument('--quiet', action='store_true', help='no progress line')
    return ap.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    """Bring a mission up, watch it, and bring it down."""
    args = parse_args(argv)
    try:
        cfg = load_config(args.scenario)
    except (ScenarioError, ParameterError) as exc:
        print('run_mission: %s' % exc, file=sys.stderr)
        return 2
    if not (args.real_time_factor > 0.0 and math.isfinite(args.real_time_factor)):
        print('run_mission: --real-time-factor must be a finite number > 0', file=sys.stderr)
        return 2
    time_limit = cfg.mission.time_limit if args.time_limit is None else args.time_limit
    domain = args.domain_id if args.domain_id is not None else processes.claim_domain_id()
    log_dir = args.log_dir or tempfile.mkdtemp(prefix='vf-mission-%s-' % cfg.name)
    os.makedirs(log_dir, exist_ok=True)
    env = processes.local_dds_env(domain, log_dir)
    os.environ.update({k: env[k] for k in ('ROS_AUTOMATIC_DISCOVERY_RANGE', 'ROS_DOMAIN_ID',
                                           'ROS_LOG_DIR')})
    bag = None
    if not args.no_bag:
        bag = os.path.abspath(args.bag or os.path.join(
            'bags', '%s-%s' % (cfg.name, time.strftime('%Y%m%d-%H%M%S'))))
        if os.path.exists(bag):
            print('run_mission: bag folder %s exists already' % bag, file=sys.stderr)
            return 2
    # Subscribers of /odom the sim waits for: the three nodes, the monitor, the recorder.
    n_subs = 4 + (1 if bag else 0)
    old = {s: signal.signal(s, _raise_interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
    children: list[processes.Child] = []
    monitor = None
    status = 1
    try:
        from mission_tools.monitor import Monitor
        monitor = Monitor()
        if bag:
            children.append(start_node('recorder', recorder_command(bag, cfg.path), env,
                                       log_dir))
        sim_params = {'mode': args.mode,
                      'real_time_factor': repr(float(args.real_time_factor)),
                      'lockstep_min_subscribers': str(n_subs),
                      'wait_for_recorder': 'true' if bag else 'false'}
        for node in SUITE_NODES:
            children.append(start_node(node, node_command(node, cfg.path, sim_params), env,
                                       log_dir))
        print('run_mission: %s (%s), %s mode, ROS_DOMAIN_ID=%d, logs in %s%s'
              % (cfg.name, cfg.mission.title, args.mode, domain, log_dir,
                 ', bag %s' % bag if bag else ''), flush=True)
        status = supervise(monitor, children, time_limit, args)
    except Interrupted as exc:
        print('\nrun_mission: %s: stopping' % exc, file=sys.stderr)
        status = 130
    except FileNotFoundError as exc:
        print('run_mission: %s' % exc, file=sys.stderr)
        status = 2
    finally:
        for s, h in old.items():
            signal.signal(s, signal.SIG_IGN)
        order = sorted(children, key=lambda c: STOP_ORDER.index(c.name))
        processes.stop(order)
        if monitor is not None:
            monitor.close()
        for s, h in old.items():
            signal.signal(s, h)
    if bag and status in (0, 1) and os.path.isdir(bag):
        print('run_mission: bag written to %s' % bag)
    return status


def supervise(monitor: 'object', children: list, time_limit: float,
              args: argparse.Namespace) -> int:
    """Wait for the graph, show progress, and decide how the mission ended."""
    tty = sys.stdout.isatty() and not args.quiet
    t0 = time.monotonic()
    while not monitor.graph_ready(SUITE_NODES):
        dead = [c for c in children if c.proc.poll() is not None]
        if dead:
            return report_dead(dead)
        if time.monotonic() - t0 > args.startup_timeout:
            print('run_mission: the graph did not come up within %.0f s (missing: %s)'
                  % (args.startup_timeout, ', '.join(monitor.missing(SUITE_NODES))),
                  file=sys.stderr)
            return 1
        monitor.spin(0.05)
    last_print = -1e9
    while True:
        monitor.spin(0.05)
        dead = [c for c in children if c.proc.poll() is not None]
        if dead:
            if tty:
                print()
            return report_dead(dead)
        line = monitor.progress_line()
        if tty:
            sys.stdout.write('\r' + line.ljust(100)[:100])
            sys.stdout.flush()
        elif not args.quiet and monitor.sim_time - last_print >= 60.0:
            print(line, flush=True)
            last_print = monitor.sim_time
        if monitor.complete:
            if tty:
                print()
            # The sim halts at the final state; let the last messages reach the recorder.
            end = time.monotonic() + 0.5
            while time.monotonic() < end:
                monitor.spin(0.05)
            print('run_mission: mission complete at t = %.1f s (sim), %.1f s wall'
                  % (monitor.sim_time, time.monotonic() - t0))
            return 0
        if monitor.sim_time > time_limit:
            if tty:
                print()
            print('run_mission: sim-time limit %.0f s reached before completion' % time_limit,
                  file=sys.stderr)
            return 1


def report_dead(dead: list) -> int:
    """Say which node died and show the end of its log."""
    for c in dead:
        print('run_mission: %s exited with code %s; last output:\n%s'
              % (c.name, c.proc.returncode, c.tail()), file=sys.stderr)
    return 1


if __name__ == '__main__':
    sys.exit(main())
