"""
Launch-free bring-up: ``ros2 run ship_bringup run_mission --scenario paper_straight``.

Checks everything it can before any process starts (every command-line value against its
parameter's range, the scenario's sections, keys and values, the domain-id lock, that the log
and bag folders can be written), then sets the DDS environment (LOCALHOST discovery unless
``--discovery-range``, a free or the given ROS_DOMAIN_ID, a log folder), writes the checked
scenario as the nodes' parameter file, starts the four nodes as separate processes (and the
bag recorder unless ``--no-bag``), waits for the graph, shows progress (sim time, leg,
cross-track error) on one updating line, and stops everything - SIGINT, then a deadline -
when the mission completes, the waypoint manager reports it failed (/mission_failed) or a
leg infeasible (/diagnostics), a node dies, the sim-time limit or the wall-clock limit passes,
sim time stops advancing, a second /clock, /odom (or control-chain) publisher appears, or on
Ctrl-C. Exit status: 0 only on completion; 1 on failure; 2 for a bad scenario or arguments
(one line, before anything starts); 130 on Ctrl-C. No process outlives it.

The nodes are managed (ship_ros.lifecycle): started with ``autostart:=false``, they are
configured (each validates its parameters) and then activated, the sim last, through their
``change_state`` services; ``--unmanaged`` starts them active instead. ``--namespace NAME``
puts the whole suite (nodes, topics, services, the recorder and the monitor) under ``/NAME``,
locks (domain, namespace) instead of the domain, and watches for duplicate publishers in that
namespace only: two missions in two namespaces can share one ``--domain-id``.

``--await-goal``: the suite comes up without a route (the ship holds its heading) and follows
the routes it is sent through the ``/follow_path`` action (vf_interfaces/action/FollowPath) or
on ``/waypoints``, holding its course between them; a route that completes or fails ends its
goal, not the run, and routes are expected input (not reported as changes from outside, taken
even with ``--locked``). Each goal may take the scenario's time limit; the run has none. It
runs until Ctrl-C or SIGTERM (exit status 0 when its one bag, of the whole run, is complete),
``--wall-limit``, or a fault.
"""

import argparse
import json
import math
import os
import re
import signal
import sys
import tempfile
import time
from dataclasses import dataclass

import yaml

from ship_bringup import dds_shm, processes
from ship_common import cli, domains
from ship_common.interrupts import interruptible, note, signal_name, signal_seen
from ship_common.params import ParameterError, Spec, spec_of
from ship_common.registry import node as node_spec, STOP_ORDER
from ship_common.scenario import node_parameters, ScenarioError
from ship_common.timeutil import seconds_to_ns
from ship_mission.scenario_values import scenario_values
from ship_mission.suite_config import (load_config, MissionParams, NODE_SHIP, SUITE_NODES,
                                       time_limit_reason, write_params_file)
from ship_sim.settings import SimNodeSettings


def namespace_args(namespace: str) -> list[str]:
    """
    ROS arguments that put a node into ``namespace`` ('' or '/': none).

    ``__ns`` moves every relative name; /clock is remapped too, since rclpy's sim-time
    subscription is absolute and each namespace's sim owns its own time.
    """
    ns = namespace.strip('/')
    if not ns:
        return []
    return ['-r', '__ns:=/%s' % ns, '-r', '/clock:=/%s/clock' % ns]


def node_command(node: str, scenario_path: str, sim_params: dict[str, str] | None = None,
                 namespace: str = '', managed: bool = False, locked: bool = False,
                 overrides: dict[str, dict[str, str]] | None = None) -> list[str]:
    """Command line of one suite node with the scenario file (ship_sim's and others' overrides)."""
    spec = node_spec(node)
    cmd = [processes.executable(spec.package, spec.executable), '--ros-args', '--params-file',
           scenario_path] + namespace_args(namespace)
    if managed:
        cmd += ['-p', 'autostart:=false']
    if locked:
        cmd += ['-p', 'locked:=true']
    if node == 'ship_sim':
        for key, value in (sim_params or {}).items():
            cmd += ['-p', '%s:=%s' % (key, value)]
    for key, value in (overrides or {}).get(node, {}).items():
        cmd += ['-p', '%s:=%s' % (key, value)]
    return cmd


def await_goal_overrides(time_limit: float) -> dict[str, dict[str, str]]:
    """
    Parameters of ``--await-goal``: a route's end ends its goal, not the run.

    The waypoint manager starts without a route and gives each goal the scenario's time limit;
    the sim neither halts at a route's completion or failure nor at a time limit.
    """
    return {'waypoint_manager': {'await_goal': 'true',
                                 'goal_time_limit': repr(float(time_limit))},
            'ship_sim': {'halt_on_mission_complete': 'false', 'time_limit': '0.0'}}


def navsat_command(scenario_path: str, namespace: str = '') -> list[str]:
    """Command line of the navsat_adapter (the scenario's datum in its ``/**`` section)."""
    return ([processes.executable('ship_navsat', 'navsat_adapter_node'), '--ros-args',
             '--params-file', scenario_path] + namespace_args(namespace))


#: Managed start: the order of activation (the producer of time last).
ACTIVATE_ORDER = ('waypoint_manager', 'vf_guidance', 'heading_autopilot', 'ship_sim')
#: ROS_DOMAIN_ID values Fast DDS accepts (its port formula overflows past 232).
DOMAIN_ID = Spec('ROS_DOMAIN_ID', '', 0, 232)
#: Limits of the supervisor's own options.
STARTUP_TIMEOUT = Spec('Wall time to wait for the graph', 's', 0.0, 3600.0, low_open=True)
WALL_LIMIT = Spec('Wall-clock limit of the whole mission', 's', 0.0, 1e7, low_open=True)
STALL_TIMEOUT = Spec('Wall time without sim-time progress that ends the mission', 's', 0.0,
                     1e6, low_open=True)
LIVE_PORT = Spec('TCP port of the live view (0: any free port)', '1', 0, 65535)
DISCOVERY_RANGES = ('LOCALHOST', 'SUBNET', 'SYSTEM_DEFAULT', 'OFF')


def recorder_command(bag: str, scenario_path: str, lockstep: bool = False,
                     namespace: str = '') -> list[str]:
    """Command line of the bag recorder writing ``bag`` for the scenario file (and its values)."""
    return ([processes.executable('ship_bags', 'bag_recorder'), '--out', bag,
             '--scenario', scenario_path,
             '--checked-values', json.dumps(scenario_values(scenario_path))]
            + (['--lockstep'] if lockstep else [])
            + ['--ros-args', '-p', 'use_sim_time:=true'] + namespace_args(namespace))


#: Wall time [s] the shutdown waits for the recorder to hold every answer to the last state
#: (after an interrupt: the shorter one).
RECORDER_DRAIN_TIMEOUT = 30.0
RECORDER_DRAIN_TIMEOUT_INTERRUPTED = 5.0


def bag_problem(bag: str) -> str | None:
    """Return why the bag at ``bag`` is not a finished recording (None when it is)."""
    import yaml
    try:
        with open(os.path.join(bag, 'metadata.yaml'), encoding='utf-8') as f:
            info = (yaml.safe_load(f) or {}).get('rosbag2_bagfile_information') or {}
    except (OSError, yaml.YAMLError) as exc:
        return 'no readable metadata.yaml (%s)' % exc
    custom = info.get('custom_data') or {}
    if custom.get('write_error'):
        return 'write error: %s' % custom['write_error']
    if custom.get('closed_cleanly') != 'true':
        return 'the recorder did not close it (closed_cleanly: false)'
    return None


def drain_recorder(monitor: 'object', deadline: float, children: list) -> bool:
    """
    Wait until the recorder holds every answer to the last state the monitor saw.

    Returns False when ``deadline`` [s, monotonic] passes first (the bag then names what it
    lacks) or the recorder is gone.
    """
    rec = [c for c in children if c.name == 'bag_recorder']
    while time.monotonic() < deadline:
        if not rec or rec[0].proc.poll() is not None:
            return False
        if monitor.recorder_complete >= monitor.sim_time - 1e-6:
            return True
        monitor.spin(0.05)
    return False


def live_view_command(scenario_path: str, port: int, namespace: str = '') -> list[str]:
    """Command line of the live view (Foxglove WebSocket on 127.0.0.1:``port``)."""
    return [processes.executable('ship_bringup', 'live_view'), '--scenario', scenario_path,
            '--port', str(port), '--ros-args', '-p', 'use_sim_time:=true'
            ] + namespace_args(namespace)


#: A namespace: ROS name tokens (a letter or _, then letters, digits, _) joined by '/'.
NAMESPACE_RE = re.compile(r'^/?[A-Za-z_][A-Za-z0-9_]*(/[A-Za-z_][A-Za-z0-9_]*)*$')


#: The live view's log line that says where it listens (ship_bringup.live_view).
LIVE_ADDRESS = re.compile(r'Foxglove WebSocket server on (ws://[0-9.]+:\d+)')


def live_address(log_path: str) -> str | None:
    """Return the ws:// address the live view listens on, from its log (None: not yet)."""
    try:
        with open(log_path, encoding='utf-8', errors='replace') as f:
            found = LIVE_ADDRESS.search(f.read())
    except FileNotFoundError:
        return None
    return found.group(1) if found else None


def namespace_arg(text: str) -> str:
    """Argparse type: a ROS namespace, returned as '/a/b' ('' or '/' for none)."""
    if text.strip('/') == '':
        return ''
    if not NAMESPACE_RE.match(text.rstrip('/')) or '__' in text:
        raise argparse.ArgumentTypeError(
            'invalid namespace %r: ROS name tokens (letters, digits, _; not starting with a '
            'digit) separated by /' % text)
    return '/' + text.strip('/')


def namespace_params_file(path: str, namespace: str) -> str:
    """
    Rewrite a parameter file's node sections for ``namespace`` (``ship_sim`` -> ``/NS/ship_sim``).

    rcl matches a section by the node's fully qualified name: ``ship_sim`` means
    ``/ship_sim``, which a node in a namespace is not. ``/**`` (every node) stays.
    """
    if not namespace:
        return path
    with open(path, encoding='utf-8') as f:
        doc = yaml.safe_load(f)
    out = {('%s/%s' % (namespace, k) if not k.startswith('/') else k): v
           for k, v in doc.items()}
    with open(path, 'w', encoding='utf-8') as f:
        yaml.safe_dump(out, f, sort_keys=False)
    return path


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


class UsageError(Exception):
    """A command-line value was refused (exit status 2, one line)."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:   # one line instead of usage + message + exit
        raise UsageError(message)


def default_wall_limit(time_limit: float, mode: str, real_time_factor: float,
                       startup_timeout: float) -> float:
    """
    Wall-clock limit [s] when none is given: the sim-time limit at the slowest sane pace.

    Realtime runs at ``real_time_factor``: 1.5 times the sim-time limit at that pace. Lockstep
    runs as fast as the machine allows (well above real time): it is given real time, 1x. Plus
    the start-up timeout and 30 s to start and stop.
    """
    pace = real_time_factor / 1.5 if mode == 'realtime' else 1.0
    return startup_timeout + time_limit / pace + 30.0


def default_stall_timeout(mode: str, real_time_factor: float, control_period: float) -> float:
    """
    Wall time [s] without sim-time progress that ends a mission, when none is given.

    A lockstep sim waits for the command of each state (a node that stalls for a moment is
    waited for, and the run stays exact); a chain frozen for 30 s ends the mission. Realtime:
    30 s or 10 control periods of wall time, whichever is longer.
    """
    if mode == 'realtime':
        return max(30.0, 10.0 * control_period / real_time_factor)
    return 30.0


def publisher_fault(counts: dict[str, int], domain_id: int, namespace: str = ''
                    ) -> str | None:
    """Reason to stop when a topic of one publisher has more (another mission on the domain)."""
    extra = ['%s%s has %d publishers' % (namespace, t, n) for t, n in sorted(counts.items())
             if n > 1]
    if not extra:
        return None
    return ('%s: another mission or node publishes on ROS_DOMAIN_ID %d%s, and the two would mix'
            % (', '.join(extra), domain_id,
               ' in namespace %s' % namespace if namespace else ''))


@dataclass
class Guard:
    """
    Decides, from what the supervisor sees, whether a running mission must be stopped (pure).

    :param time_limit: sim-time limit [s]
    :param wall_limit: wall-clock limit [s] since the supervisor started
    :param stall_timeout: wall time [s] sim time may stand still
    """

    time_limit: float
    wall_limit: float
    stall_timeout: float
    _sim: float = -math.inf
    _since: float = 0.0

    def check(self, sim_time: float, wall: float) -> str | None:
        """Return the reason to stop, or None; ``wall`` [s] since the supervisor started."""
        if sim_time >= self.time_limit:
            return time_limit_reason(self.time_limit)
        if wall > self.wall_limit:
            return ('wall-clock limit %.0f s reached at t = %.1f s (sim) before completion'
                    % (self.wall_limit, sim_time))
        if sim_time != self._sim:
            self._sim, self._since = sim_time, wall
        elif wall - self._since > self.stall_timeout:
            return ('sim time has not advanced from t = %.1f s for %.0f s (wall): the suite is '
                    'stalled' % (sim_time, wall - self._since))
        return None


def output_dir_problem(folder: str) -> str | None:
    """Create ``folder`` if needed and try a file in it; return what is wrong, or None."""
    try:
        os.makedirs(folder, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        return '%s: %s' % (exc.filename or folder, exc.strerror or exc)
    return None


def _raise_interrupt(signum: int, frame: object) -> None:
    note(signum)     # whatever this raises inside rclpy's conversion counts as the signal
    raise Interrupted(signal.Signals(signum).name)


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser; a refused value raises UsageError (one line)."""
    ap = _Parser(prog='run_mission', description=__doc__.splitlines()[1])
    cli.add_scenario(ap, default='paper_straight')
    mode = spec_of(SimNodeSettings, 'mode')
    ap.add_argument('--mode', choices=mode.choices, default='lockstep',
                    help="ship_sim's mode: lockstep (each step waits for the rudder command) "
                    'or realtime (a wall-clock timer at --real-time-factor) (default: '
                    '%(default)s)')
    rtf = spec_of(SimNodeSettings, 'real_time_factor')
    ap.add_argument('--real-time-factor', default=1.0, type=cli.number(rtf), metavar='X',
                    help="ship_sim's real_time_factor: %s" % rtf.text())
    limit = spec_of(MissionParams, 'time_limit')
    ap.add_argument('--time-limit', default=None, type=cli.number(limit), metavar='S',
                    help="%s (default: the scenario's mission.time_limit)" % limit.text())
    ap.add_argument('--wall-limit', default=None, type=cli.number(WALL_LIMIT), metavar='S',
                    help='wall-clock limit [s] (default: the sim-time limit at real time in '
                    'lockstep, 1.5 x its wall time at the real-time factor in realtime, plus '
                    'the start-up timeout and 30 s)')
    ap.add_argument('--stall-timeout', default=None, type=cli.number(STALL_TIMEOUT), metavar='S',
                    help='end the mission when sim time has not advanced for this many wall '
                    'seconds (default: 30, realtime: at least 10 control periods)')
    ap.add_argument('--bag', default=None, metavar='DIR', help='bag folder to record to (default: '
                    'bags/<scenario>-<time>)')
    ap.add_argument('--no-bag', action='store_true', help='do not record a bag')
    ap.add_argument('--log-dir', default=None, metavar='DIR', help="folder for the nodes' logs")
    ap.add_argument('--domain-id', default=None, type=cli.number(DOMAIN_ID, integer=True),
                    metavar='ID',
                    help='ROS_DOMAIN_ID 0-232 (default: a free one in 10-101); locked like '
                    'an automatic one, so two missions never share it')
    ap.add_argument('--discovery-range', choices=DISCOVERY_RANGES, default='LOCALHOST',
                    help='ROS_AUTOMATIC_DISCOVERY_RANGE for the nodes (default LOCALHOST; '
                    'ROS_STATIC_PEERS passes through)')
    ap.add_argument('--startup-timeout', default=30.0, type=cli.number(STARTUP_TIMEOUT),
                    metavar='S',
                    help='wall seconds to wait for the graph')
    ap.add_argument('--namespace', default='', type=namespace_arg, metavar='NS',
                    help='ROS namespace of the suite (every topic, node and service under '
                    '/NAME); two missions in two namespaces may share a --domain-id')
    ap.add_argument('--live', action='store_true',
                    help='serve the mission to Foxglove (live_view) on ws://127.0.0.1:PORT')
    ap.add_argument('--live-port', default=8765, type=cli.number(LIVE_PORT, integer=True),
                    metavar='PORT', help="with --live: the live view's --port (default 8765; "
                    '0: any free port, named in LOG_DIR/live_view.log)')
    ap.add_argument('--unmanaged', action='store_true',
                    help='start the nodes active (autostart), as ros2 run does, instead of '
                    'driving their lifecycle transitions (configure, then activate)')
    ap.add_argument('--locked', action='store_true',
                    help='the nodes refuse every change from outside while the mission runs '
                    '(parameter sets, lifecycle transitions, pause and resume, new routes); '
                    'without it such changes are taken, and reported')
    ap.add_argument('--await-goal', action='store_true',
                    help='come up without a route and follow the routes sent through the '
                    '/follow_path action (or /waypoints) until Ctrl-C; one bag for the run')
    cli.add_quiet(ap, 'progress line')
    return ap


def parse_args(argv: list[str] | None) -> argparse.Namespace:
    """Command-line interface; a refused value raises UsageError (one line)."""
    return build_parser().parse_args(argv)


def preflight(args: argparse.Namespace) -> tuple:
    """
    Check everything before any process starts; return (cfg, domain, log_dir, bag).

    Raises UsageError with the one line to print.
    """
    try:
        cfg = load_config(args.scenario)
    except (ScenarioError, ParameterError) as exc:
        raise UsageError(str(exc)) from None
    log_dir = args.log_dir or tempfile.mkdtemp(prefix='vf-mission-%s-' % cfg.name)
    problem = output_dir_problem(log_dir)
    if problem:
        raise UsageError('cannot write the log folder: %s' % problem)
    bag = None
    if not args.no_bag:
        bag = os.path.abspath(args.bag or os.path.join(
            'bags', '%s-%s' % (cfg.name, time.strftime('%Y%m%d-%H%M%S'))))
        if os.path.exists(bag):
            raise UsageError('bag folder %s exists already' % bag)
        problem = output_dir_problem(os.path.dirname(bag))
        if problem:
            raise UsageError('cannot write the bag: %s' % problem)
    if args.domain_id is not None:
        domain = args.domain_id
        if not domains.lock_domain_id(domain, args.namespace):
            raise UsageError('ROS_DOMAIN_ID %d%s is in use by another mission on this machine '
                             '(%s is locked); give another --domain-id or leave it out'
                             % (domain, ' namespace %s' % args.namespace if args.namespace
                                else '', domains.domain_lock_path(domain, args.namespace)))
    else:
        try:
            domain = domains.claim_domain_id()
        except RuntimeError as exc:
            raise UsageError(str(exc)) from None
    return cfg, domain, log_dir, bag


@interruptible('run_mission')
def main(argv: list[str] | None = None) -> int:
    """Bring a mission up, watch it, and bring it down."""
    try:
        args = parse_args(argv)
        cfg, domain, log_dir, bag = preflight(args)
        args.log_dir_used = log_dir
        # Subscribers of /odom the sim waits for: the three nodes, the monitor, the recorder,
        # the live view.
        n_subs = 4 + (1 if bag else 0) + (1 if args.live else 0)
        time_limit = cfg.mission.time_limit if args.time_limit is None else args.time_limit
        # The sim halts at the limit itself, at the state run_batch ends at; the supervisor
        # then sees sim time at the limit and stops the rest.
        sim_params = {'mode': args.mode, 'time_limit': repr(float(time_limit)),
                      'real_time_factor': repr(float(args.real_time_factor)),
                      'lockstep_min_subscribers': str(n_subs),
                      'wait_for_recorder': 'true' if bag else 'false'}
        # The checked scenario, each value in its parameter's type, is what the nodes read.
        params_file = namespace_params_file(
            write_params_file(cfg, os.path.join(log_dir, 'params.yaml')), args.namespace)
        overrides = await_goal_overrides(time_limit) if args.await_goal else None
        commands = [(node, node_command(node, params_file, sim_params, args.namespace,
                                        managed=not args.unmanaged, locked=args.locked,
                                        overrides=overrides))
                    for node in SUITE_NODES]
        if node_parameters(cfg.raw, NODE_SHIP).get('publish_fix'):
            # The sim publishes the GNSS, not /odom: the adapter makes /odom (the sim's gate
            # waits for its /fix subscription).
            commands.append(('navsat_adapter', navsat_command(params_file, args.namespace)))
        if bag:
            recorder = recorder_command(bag, cfg.path, args.mode == 'lockstep', args.namespace)
            commands.insert(0, ('bag_recorder', recorder))
        if args.live:
            commands.insert(0, ('live_view', live_view_command(cfg.path, args.live_port,
                                                               args.namespace)))
    except (UsageError, FileNotFoundError, OSError) as exc:
        print('run_mission: %s' % exc, file=sys.stderr)
        return 2
    guard = Guard(math.inf if args.await_goal else time_limit,
                  args.wall_limit or (WALL_LIMIT.high if args.await_goal else default_wall_limit(
                      time_limit, args.mode, args.real_time_factor, args.startup_timeout)),
                  args.stall_timeout or default_stall_timeout(
                      args.mode, args.real_time_factor, cfg.mission.control_period))
    env = processes.local_dds_env(domain, log_dir, args.discovery_range)
    processes.adopt_dds_env(env)   # the monitor (rclpy in this process) joins the same set-up
    old = {s: signal.signal(s, _raise_interrupt) for s in (signal.SIGINT, signal.SIGTERM)}
    children: list[processes.Child] = []
    segments: set[str] = set()      # the children's shared-memory segments (dds_shm)
    monitor = None
    status = 1
    drained = True
    try:
        from ship_bringup.monitor import Monitor
        monitor = Monitor(args.namespace, routes_expected=args.await_goal)
        for name, cmd in commands:
            children.append(start_node(name, cmd, env, log_dir))
        print('run_mission: %s (%s), %s mode, ROS_DOMAIN_ID=%d%s%s, logs in %s%s'
              % (cfg.name, cfg.mission.title, args.mode, domain,
                 ', namespace %s' % args.namespace if args.namespace else '',
                 '' if args.discovery_range == 'LOCALHOST'
                 else ', discovery %s' % args.discovery_range, log_dir,
                 ', bag %s' % bag if bag else ''), flush=True)
        status = supervise(monitor, children, guard, domain, args, segments,
                           os.path.join(log_dir, 'live_view.log') if args.live else None)
    except Interrupted as exc:
        print('\nrun_mission: %s: stopping' % exc, file=sys.stderr)
        status = 0 if args.await_goal else 130     # the end of an --await-goal run
    except FileNotFoundError as exc:
        print('run_mission: %s' % exc, file=sys.stderr)
        status = 2
    except Exception:
        # The signal's Interrupted, raised inside rclpy's message conversion, comes out as
        # another exception (RuntimeError: Unable to convert call argument): still the signal.
        sig = signal_seen()
        if sig is None:
            raise
        print('\nrun_mission: %s: stopping' % signal_name(sig), file=sys.stderr)
        status = 130
    finally:
        for s, h in old.items():
            signal.signal(s, signal.SIG_IGN)
        order = sorted(children, key=lambda c: STOP_ORDER.index(c.name))
        if bag and monitor is not None and order:
            # The producer of time first (a halted sim makes no more states; one still
            # stepping would), then every answer to the last state into the bag, then the rest.
            halted = monitor.sim_halted or (not args.await_goal and (
                monitor.complete or bool(monitor.failure) or monitor.sim_time >= time_limit))
            if not halted:
                processes.stop([c for c in order if c.name == 'ship_sim'])
            wait = (RECORDER_DRAIN_TIMEOUT_INTERRUPTED if status == 130
                    else RECORDER_DRAIN_TIMEOUT)
            if not drain_recorder(monitor, time.monotonic() + wait, children):
                drained = False
                print('run_mission: the recorder did not confirm every answer to the last '
                      'state (t = %.1f s); the bag says what it lacks' % monitor.sim_time,
                      file=sys.stderr)
        segments |= dds_shm.segments_held_by({c.proc.pid for c in children})
        processes.stop(order)
        # What Fast DDS left in /dev/shm of children that did not shut down cleanly.
        dds_shm.remove_dead(segments)
        if monitor is not None:
            monitor.close()
        for s, h in old.items():
            signal.signal(s, h)
    if monitor is not None and monitor.changes:
        print('run_mission: %d change%s from outside during the mission (listed above): '
              'its results are not those of the scenario alone'
              % (len(monitor.changes), '' if len(monitor.changes) == 1 else 's'),
              file=sys.stderr)
    if bag and monitor is not None and monitor.changes and not bag_problem(bag):
        note_outside_changes(bag, monitor.changes)
    if bag and status in (0, 1) and os.path.isdir(bag):
        problem = bag_problem(bag) or bag_tail_problem(
            bag, last_state_ns(monitor, cfg.mission.control_period), cfg.mission.control_period)
        if problem is None and not drained:
            problem = 'the recorder did not confirm every answer to the last state in time'
        if problem:
            print('run_mission: the bag %s is not complete: %s' % (bag, problem),
                  file=sys.stderr)
            status = 1
        elif status == 0:
            print('run_mission: bag written to %s' % bag)
        else:
            print('run_mission: the bag %s holds the mission up to its stop' % bag,
                  file=sys.stderr)
    return status


def last_state_ns(monitor: 'object', control_period: float) -> int | None:
    """
    Return the stamp [ns] of the last state the sim produced, as the supervisor knows it.

    The sim's halt status names the state (its index times the step); a sim stopped from
    outside, the last /odom the monitor saw (None: none seen).
    """
    if monitor is None:
        return None
    seen = seconds_to_ns(monitor.sim_time) if monitor.sim_time > 0.0 else None
    steps = getattr(monitor, 'halt_steps', None)
    if steps is not None:
        halted = steps * seconds_to_ns(control_period)
        return halted if seen is None else max(halted, seen)
    return seen


def note_outside_changes(bag: str, changes: list) -> None:
    """Write the changes from outside into the bag's metadata (``outside_changes``, JSON)."""
    import json
    from ship_bags.bag_writer import amend_custom_data
    try:
        amend_custom_data(bag, {'outside_changes': json.dumps([c._asdict() for c in changes])})
    except (OSError, ValueError, KeyError, TypeError) as exc:
        print('run_mission: the changes from outside could not be written into the metadata '
              'of the bag (%s); they are in its /outside_changes topic' % exc, file=sys.stderr)


def bag_tail_problem(bag: str, last_ns: int | None, control_period: float) -> str | None:
    """Name in the bag the states after its last one up to ``last_ns``; return why, or None."""
    from ship_bags.recording import name_missing_tail
    if last_ns is None:
        return None
    try:
        tail = name_missing_tail(bag, last_ns, seconds_to_ns(control_period))
    except (OSError, ValueError, KeyError) as exc:
        return 'its metadata cannot be amended (%s)' % exc
    if tail is None:
        return None
    return ('it lacks the last %d states the sim produced (t = %.1f-%.1f s); its metadata '
            'names them' % (tail['count'], tail['first_ns'] * 1e-9, tail['last_ns'] * 1e-9))


def supervise(monitor: 'object', children: list, guard: Guard, domain: int,
              args: argparse.Namespace, segments: set[str] | None = None,
              live_log: str | None = None) -> int:
    """
    Wait for the graph, show progress, and decide how the mission ended.

    With ``live_log`` (the live view's log), its ws:// address is printed once it listens.

    ``segments`` gets the children's Fast DDS shared-memory segments once the graph is up
    (:mod:`ship_bringup.dds_shm`: a child killed later leaves its own behind).
    """
    tty = sys.stdout.isatty() and not args.quiet
    t0 = time.monotonic()

    def stop(reason: str) -> int:
        if tty:
            print()
        print('run_mission: %s' % reason, file=sys.stderr)
        return 1

    while not monitor.graph_ready(SUITE_NODES):
        dead = [c for c in children if c.proc.poll() is not None]
        if dead:
            return report_dead(dead)
        if time.monotonic() - t0 > args.startup_timeout:
            return stop('the graph did not come up within %.0f s (missing: %s)'
                        % (args.startup_timeout, ', '.join(monitor.missing(SUITE_NODES))))
        monitor.spin(0.05)
    if segments is not None:
        segments |= dds_shm.segments_held_by({c.proc.pid for c in children})
    if not args.unmanaged:
        # Managed start: configure every node (each validates its parameters), then activate
        # them, the sim last (its start gate opens once the chain is active).
        for label, order in (('configure', SUITE_NODES), ('activate', ACTIVATE_ORDER)):
            for node in order:
                why = monitor.transition(node, label, args.startup_timeout)
                if why:
                    dead = [c for c in children if c.proc.poll() is not None]
                    return report_dead(dead) if dead else stop(why)
    last_print = -1e9
    last_graph = -1e9
    reported = 0        # changes from outside printed so far
    live_log = (os.path.join(args.log_dir_used, 'live_view.log')
                if args.live and getattr(args, 'log_dir_used', None) else None)
    while True:
        monitor.spin(0.05)
        if live_log:
            address = live_address(live_log)
            if address:
                print('%srun_mission: live view on %s (Foxglove: Open connection, Foxglove '
                      'WebSocket; layout: docs/foxglove_layout.json)'
                      % ('\n' if tty else '', address), flush=True)
                live_log = None
        dead = [c for c in children if c.proc.poll() is not None]
        if dead:
            if tty:
                print()
            return report_dead(dead)
        wall = time.monotonic() - t0
        if wall - last_graph >= 0.5:
            last_graph = wall
            reason = publisher_fault(monitor.publisher_counts(), domain, args.namespace)
            if reason:
                return stop(reason)
        if live_log is not None:
            address = live_address(live_log)
            if address is not None:
                live_log = None
                if tty:
                    print()
                print('run_mission: live view on %s (Foxglove: Open connection, Foxglove '
                      'WebSocket)' % address, flush=True)
        for change in monitor.changes[reported:]:
            if tty:
                print()
            print('run_mission: %s' % change.line(), file=sys.stderr, flush=True)
        reported = len(monitor.changes)
        line = monitor.progress_line()
        if tty:
            sys.stdout.write('\r' + line.ljust(100)[:100])
            sys.stdout.flush()
        elif not args.quiet and monitor.sim_time - last_print >= 60.0:
            print(line, flush=True)
            last_print = monitor.sim_time
        reason = guard.check(monitor.sim_time, time.monotonic() - t0)
        if args.await_goal:
            # A route's end ends its goal (the waypoint manager says so in the result).
            if reason:
                return stop(reason)
            continue
        if reason or monitor.complete:
            # The sim halts at the final state (or at the time limit): let the last messages
            # reach the recorder, and the verdict on that state reach the monitor, so that a
            # mission completed (or failed) at the limit's state is reported as such.
            end = time.monotonic() + 0.5
            while time.monotonic() < end:
                monitor.spin(0.05)
        if monitor.complete:
            if tty:
                print()
            print('run_mission: mission complete at t = %.1f s (sim), %.1f s wall'
                  % (monitor.end_time(), time.monotonic() - t0))
            return 0
        if monitor.failure:
            if tty:
                print()
            print('run_mission: mission failed at t = %.1f s (sim), %.1f s wall: %s'
                  % (monitor.end_time(), time.monotonic() - t0, monitor.failure),
                  file=sys.stderr)
            return 1
        if reason:
            return stop(reason)


def report_dead(dead: list) -> int:
    """Say which node died and show the end of its log."""
    for c in dead:
        print('run_mission: %s exited with code %s; last output:\n%s'
              % (c.name, c.proc.returncode, c.tail()), file=sys.stderr)
    return 1


if __name__ == '__main__':
    sys.exit(main())
