"""
SIGINT or SIGTERM at a node under load: exit 0 and no traceback (real processes, DDS).

The node is up when it says so on stderr (its first log line); then the test floods it with
odometry and path references (so that signals land in rclpy's message conversion too, where a
KeyboardInterrupt once became 'RuntimeError: Unable to convert call argument', exit 1) and
sends the signal after a random delay. A signal during the interpreter's own start-up, before
the node module is imported, is outside this test (docs/inputs_and_gaps.md).
"""

import os
import random
import signal
import subprocess
import sys
import threading
import time

import pytest
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry

from ship_ros.ros_conversions import fill_odometry, fill_path_reference
from ship_testing.node_harness import RosHarness

DEADLINE = 120.0     # [s] only a hang reaches it
NODES = ('vf_guidance.node', 'waypoint_manager.node', 'heading_autopilot.node')


def _start(module, env):
    proc = subprocess.Popen([sys.executable, '-m', module], env=env, text=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    return proc, lines, reader


@pytest.mark.parametrize('module', NODES)
@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM], ids=['SIGINT', 'SIGTERM'])
def test_a_signal_under_load_ends_the_node_with_0_and_no_traceback(module, sig):
    rnd = random.Random(hash((module, int(sig))) & 0xffff)
    with RosHarness() as h:
        odom = h.publisher(Odometry, '/odom')
        ref = h.publisher(PoseStamped, '/path_reference')
        env = dict(os.environ, ROS_DOMAIN_ID=str(h.domain_id),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        proc, lines, reader = _start(module, env)
        try:
            # Up: it subscribed to /odom (evidence from the graph, not a sleep).
            assert h.spin_until(lambda: odom.get_subscription_count() >= 1
                                or proc.poll() is not None, DEADLINE)
            assert proc.poll() is None, ''.join(lines)
            delay = rnd.uniform(0.0, 1.0)
            t0 = time.monotonic()
            k = 0
            while time.monotonic() - t0 < delay:
                k += 1
                stamp = k * 100_000_000
                odom.publish(fill_odometry(Odometry(), stamp, 0.04 * k, 5.0, 0.0, 0.4, 0.0,
                                           0.0))
                ref.publish(fill_path_reference(PoseStamped(), stamp, 0.04 * k, 0.0, 0.0))
                h.executor.spin_once(timeout_sec=0.0)
            proc.send_signal(sig)
            rc = proc.wait(timeout=DEADLINE)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        reader.join(timeout=DEADLINE)
        err = ''.join(lines)
        print('%s: %s after %.2f s and %d states: exit %d'
              % (module, signal.Signals(sig).name, delay, k, rc))
        assert rc == 0, err
        assert 'Traceback' not in err, err


def _ignore_sigint():
    signal.signal(signal.SIGINT, signal.SIG_IGN)   # as a non-interactive shell's background job


def _packages() -> list[str]:
    """Every package of src/ (each folder with a package.xml)."""
    src = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'src')
    return sorted(p for p in os.listdir(src)
                  if os.path.isfile(os.path.join(src, p, 'package.xml')))


def test_importing_a_package_leaves_an_ignored_sigint_ignored():
    """Imports have no side effects: the executables' mains set signal handling."""
    code = ('import importlib, pkgutil, signal, sys\n'
            'for p in sys.argv[1:]:\n'
            '    pkg = importlib.import_module(p)\n'
            '    for m in pkgutil.iter_modules(pkg.__path__, p + "."):\n'
            '        importlib.import_module(m.name)\n'
            '        assert signal.getsignal(signal.SIGINT) == signal.SIG_IGN, m.name\n'
            'print("ignored")')
    out = subprocess.run([sys.executable, '-c', code] + _packages(),
                         preexec_fn=_ignore_sigint, capture_output=True, text=True,
                         timeout=DEADLINE)
    assert out.stdout.strip() == 'ignored', out.stderr


def test_a_node_started_with_sigint_ignored_still_stops_on_sigint():
    with RosHarness() as h:
        odom = h.publisher(Odometry, '/odom')
        env = dict(os.environ, ROS_DOMAIN_ID=str(h.domain_id),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        proc = subprocess.Popen([sys.executable, '-m', 'heading_autopilot.node'], env=env,
                                preexec_fn=_ignore_sigint, text=True,
                                stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        try:
            assert h.spin_until(lambda: odom.get_subscription_count() >= 1
                                or proc.poll() is not None, DEADLINE)
            proc.send_signal(signal.SIGINT)
            rc = proc.wait(timeout=DEADLINE)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
        err = proc.stderr.read()
        assert rc == 0 and 'Traceback' not in err, err
