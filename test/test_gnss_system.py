"""
Over DDS: a mission fed by the sim's GNSS through navsat_adapter, with law switches in it.

One mission (lockstep, paper_straight at its geodetic datum, ``publish_fix``: the sim publishes
/fix, /heading and /fix_velocity and no /odom; run_mission starts the adapter, which makes
/odom) proves two things at once, to spend one mission instead of two:

* the adapter's /odom is the sim's state to 1e-6 m (paired with /ground_truth by stamp), one per
  state, and the mission completes through it;
* ``ros2 param set /vf_guidance guidance_law ilos`` and back to vector_field during it move
  /heading_ref by no more than the largest step of the 10 s before, plus 0.5 deg, and
  the guidance's log says the command was ramped. A leg switch steps the command by itself
  (8-14 deg on paper_straight): the steps at a change of /path_reference's gamma_p are left
  out of both sides (heading_ref carries no stamp: the i-th /heading_ref answers the i-th
  /path_reference, and the test checks that both have one per state).
"""

import math
import os
import subprocess
import threading
import time

import pytest

from ship_common.frames import yaw_from_quaternion
from ship_mission.suite_config import load_config

HANG = 600
ENV = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
#: States of the 10 s before a switch (control period 0.1 s).
BEFORE = 100
#: States after the parameter service answered over which the ramp is judged (its 10 s too).
AFTER = 150


def _gnss_scenario(folder):
    with open(load_config('paper_straight_geodetic').path, encoding='utf-8') as f:
        text = f.read()
    head = 'ship_sim:\n  ros__parameters:\n'
    assert text.count(head) == 1
    text = text.replace(head, head + '    publish_fix: true\n')
    path = os.path.join(folder, 'paper_straight_gnss.yaml')
    with open(path, 'w', encoding='utf-8') as f:
        f.write(text)
    return path


class Listener:
    """/heading_ref, the adapter's /odom and the sim's /ground_truth, on the mission's domain."""

    def __init__(self, domain):
        import rclpy
        from nav_msgs.msg import Odometry
        from rclpy.executors import SingleThreadedExecutor
        from rclpy.qos import QoSProfile
        from geometry_msgs.msg import PoseStamped
        from std_msgs.msg import Float64
        self.rclpy = rclpy
        self.ctx = rclpy.Context()
        rclpy.init(context=self.ctx, domain_id=domain)
        self.node = rclpy.create_node('gnss_test_listener', context=self.ctx)
        qos = QoSProfile(depth=1000)
        self.heading, self.gamma, self.odom, self.truth = [], [], {}, {}
        self.node.create_subscription(Float64, 'heading_ref',
                                      lambda m: self.heading.append(m.data), qos)
        self.node.create_subscription(PoseStamped, 'path_reference', self._gamma, qos)
        for topic, store in (('odom', self.odom), ('ground_truth', self.truth)):
            self.node.create_subscription(Odometry, topic, self._odom_to(store), qos)
        self.executor = SingleThreadedExecutor(context=self.ctx)
        self.executor.add_node(self.node)
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _gamma(self, msg):
        q = msg.pose.orientation
        self.gamma.append(yaw_from_quaternion(q.x, q.y, q.z, q.w))

    @staticmethod
    def _odom_to(store):
        def take(msg):
            p, q = msg.pose.pose.position, msg.pose.pose.orientation
            key = (msg.header.stamp.sec, msg.header.stamp.nanosec)
            store[key] = (p.x, p.y, yaw_from_quaternion(q.x, q.y, q.z, q.w),
                          msg.twist.twist.linear.x, msg.twist.twist.linear.y)
        return take

    def _spin(self):
        while self.ctx.ok():
            try:
                self.executor.spin_once(timeout_sec=0.1)
            except Exception:   # noqa: B902 - the context shut down under the spin
                return

    def close(self):
        self.rclpy.try_shutdown(context=self.ctx)
        self.thread.join(timeout=10)


def _wait(cond, proc, what):
    end = time.monotonic() + HANG
    while not cond():
        assert proc.poll() is None, 'run_mission ended before %s' % what
        assert time.monotonic() < end, 'never: %s' % what
        time.sleep(0.05)


def _steps(heading, gamma, i, j):
    """|heading[k+1] - heading[k]| for k in [i, j), leg switches (gamma_p moved) left out."""
    return [abs(math.remainder(heading[k + 1] - heading[k], 2.0 * math.pi))
            for k in range(i, j) if gamma[k + 1] == gamma[k]]


def test_a_gnss_fed_mission_completes_and_law_switches_are_bumpless(tmp_path):
    logs = tmp_path / 'logs'
    proc = subprocess.Popen(['ros2', 'run', 'ship_bringup', 'run_mission', '--scenario',
                             _gnss_scenario(str(tmp_path)), '--no-bag', '--quiet',
                             '--log-dir', str(logs)],
                            env=ENV, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    listener = None
    try:
        first = proc.stdout.readline()
        assert 'ROS_DOMAIN_ID=' in first, (first, proc.stderr.read())
        domain = int(first.split('ROS_DOMAIN_ID=')[1].split(',')[0])
        env = dict(ENV, ROS_DOMAIN_ID=str(domain))
        listener = Listener(domain)
        switches = []
        for law, at in (('ilos', 1200), ('vector_field', None)):
            start = at if at is not None else switches[-1][1] + AFTER + 2 * BEFORE
            _wait(lambda: len(listener.heading) >= start, proc, '%d heading commands' % start)
            i0 = len(listener.heading)
            got = subprocess.run(['ros2', 'param', 'set', '/vf_guidance', 'guidance_law', law],
                                 env=env, capture_output=True, text=True, timeout=HANG)
            assert got.stdout == 'Set parameter successful\n', (got.stdout, got.stderr)
            switches.append((i0, len(listener.heading)))
            _wait(lambda: len(listener.heading) >= switches[-1][1] + AFTER, proc,
                  'the ramp after switching to %s' % law)
        out, err = proc.communicate(timeout=HANG)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
        if listener is not None:
            listener.close()
    assert proc.returncode == 0, (out, err)
    assert 'mission complete' in out
    heading, gamma = listener.heading, listener.gamma
    assert len(heading) == len(gamma) == len(listener.truth), (
        len(heading), len(gamma), len(listener.truth))
    for (i0, i1), law in zip(switches, ('ilos', 'vector_field')):
        normal = max(_steps(heading, gamma, i0 - BEFORE, i0))
        during = max(_steps(heading, gamma, i0, i1 + AFTER))
        assert during <= normal + math.radians(0.5), (
            law, i0, i1, math.degrees(during), math.degrees(normal))
    with open(logs / 'vf_guidance.log', encoding='utf-8') as f:
        log = f.read()
    assert log.count('heading command ramped from the old set-up over 10 s') == 2, log
    # The adapter's /odom is the sim's state: GNSS and back to 1e-6 m, once per state.
    odom, truth = listener.odom, listener.truth
    both = sorted(set(odom) & set(truth))
    assert len(both) > 5000                                   # 5866 states in-process
    for store in (odom, truth):
        assert sorted(k for k in store if k >= both[0]) == both
    for key in both:
        assert odom[key][:2] == pytest.approx(truth[key][:2], abs=1e-6), key
        assert math.remainder(odom[key][2] - truth[key][2], 2.0 * math.pi) == pytest.approx(
            0.0, abs=1e-9), key
        assert odom[key][3:] == pytest.approx(truth[key][3:], abs=1e-9), key
