"""
Stress: SIGINT or SIGTERM at a node under load, N times; count exits != 0 and tracebacks.

``scripts/with_env.sh python test/signal_stress.py MODULE N SEED [EXTRA_PYTHONPATH]``, e.g.
``waypoint_manager.node 20 1``. Each round starts the node (``python -m MODULE``), waits until
it subscribed to /odom, floods it with odometry and path references for a random 0-1 s and
sends a random one of the two signals. EXTRA_PYTHONPATH goes first on the node's PYTHONPATH
(to measure an older ``ship_common``). docs/inputs_and_gaps.md has the results.
"""

import os
import random
import signal
import subprocess
import sys
import threading
import time

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry

from ship_ros.ros_conversions import fill_odometry, fill_path_reference
from ship_testing.node_harness import RosHarness


def one_round(h, odom, ref, module, env, rnd):
    """Start, load, signal and wait for one node; return (signal, delay, rc, last line) or None."""
    sig = rnd.choice([signal.SIGINT, signal.SIGTERM])
    proc = subprocess.Popen([sys.executable, '-m', module], env=env, text=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    lines = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True)
    reader.start()
    h.spin_until(lambda: odom.get_subscription_count() >= 1 or proc.poll() is not None, 120.0)
    delay = rnd.uniform(0.0, 1.0)
    t0 = time.monotonic()
    k = 0
    while time.monotonic() - t0 < delay:
        k += 1
        stamp = k * 100_000_000
        odom.publish(fill_odometry(Odometry(), stamp, 0.04 * k, 5.0, 0.0, 0.4, 0.0, 0.0))
        ref.publish(fill_path_reference(PoseStamped(), stamp, 0.04 * k, 0.0, 0.0))
    proc.send_signal(sig)
    rc = proc.wait(timeout=120.0)
    reader.join(30.0)
    err = ''.join(lines)
    while odom.get_subscription_count() > 0:      # gone from the graph before the next one
        h.spin_for(0.05)
    if rc == 0 and 'Traceback' not in err:
        return None
    last = [line for line in err.splitlines() if line.strip()][-1:]
    return signal.Signals(sig).name, round(delay, 2), rc, last


def main() -> int:
    """Run the rounds; print the count and each bad one."""
    module, n, seed = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    extra = sys.argv[4] if len(sys.argv) > 4 else ''
    rnd = random.Random(seed)
    bad = []
    with RosHarness() as h:
        odom = h.publisher(Odometry, '/odom', 1000)
        ref = h.publisher(PoseStamped, '/path_reference', 1000)
        env = dict(os.environ, ROS_DOMAIN_ID=str(h.domain_id),
                   ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        if extra:
            env['PYTHONPATH'] = extra + os.pathsep + env.get('PYTHONPATH', '')
        for _ in range(n):
            verdict = one_round(h, odom, ref, module, env, rnd)
            if verdict is not None:
                bad.append(verdict)
    print('%s: %d of %d bad' % (module, len(bad), n))
    for b in bad:
        print('  ', b)
    return 1 if bad else 0


if __name__ == '__main__':
    sys.exit(main())
