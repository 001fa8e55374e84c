"""
A mission with a node stalled in it (test/test_system.py's paper_straight mission).

:func:`run_with_a_stall` runs run_mission and stops vf_guidance (SIGSTOP) once the mission is
under way; it continues it once the sim has said on /diagnostics that it is waiting for
/rudder_cmd (the stall lasted the sim's ``lockstep_timeout`` at least). In lockstep the sim
waits for the command of its state, so the mission must complete as if nothing happened: the
bag exact, every state equal to the in-process runner to 1e-9 (test_system's tests of that
mission check it). Stepping on with the last command, as the sim once did, left the chain one
state behind to the end.
"""

import re
import signal
import subprocess
import threading
import time

from typing import NamedTuple

import psutil
import rclpy
from diagnostic_msgs.msg import DiagnosticArray
from nav_msgs.msg import Odometry
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

HANG_S = 120.0      # a deadline only a hang reaches


def _child(sup, word):
    for child in sup.children(recursive=True):
        try:
            if word in ' '.join(child.cmdline()):
                return child
        except psutil.Error:
            pass
    return None


class Stalled(NamedTuple):
    """What :func:`run_with_a_stall` saw: run_mission's exit and output, and the stall."""

    returncode: int
    stdout: str
    stderr: str
    stopped_at: float    #: sim time of the last state seen before the stop [s]
    waited: bool         #: the sim said it was waiting for /rudder_cmd during the stall


def run_with_a_stall(cmd: list[str], env: dict) -> Stalled:
    """Run the run_mission command ``cmd``, stalling vf_guidance in it (module docstring)."""
    proc = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)
    out: list[str] = []
    stopped_at = -1.0
    waiting: list[str] = []
    reader = threading.Thread(target=lambda: out.extend(proc.stdout), daemon=True)
    err: list[str] = []
    err_reader = threading.Thread(target=lambda: err.extend(proc.stderr), daemon=True)
    context = None
    victim = None
    try:
        first = proc.stdout.readline()
        found = re.search(r'ROS_DOMAIN_ID=(\d+)', first)
        if found is None:       # refused before it started: nothing to stall
            return Stalled(proc.wait(timeout=HANG_S), first + proc.stdout.read(),
                           proc.stderr.read(), -1.0, False)
        domain = int(found.group(1))
        out.append(first)
        reader.start()
        err_reader.start()
        context = rclpy.Context()
        rclpy.init(args=[], context=context, domain_id=domain,
                   signal_handler_options=SignalHandlerOptions.NO)
        node = Node('stall_probe', context=context)
        executor = rclpy.executors.SingleThreadedExecutor(context=context)
        executor.add_node(node)
        stamps: list[float] = []
        node.create_subscription(
            Odometry, '/odom',
            lambda m: stamps.append(m.header.stamp.sec + m.header.stamp.nanosec * 1e-9), 100)
        node.create_subscription(
            DiagnosticArray, '/diagnostics',
            lambda d: waiting.extend(s.message for s in d.status
                                     if s.message == 'waiting for /rudder_cmd'), 100)

        def spin_until(cond):
            end = time.monotonic() + HANG_S
            while time.monotonic() < end and not cond() and proc.poll() is None:
                executor.spin_once(timeout_sec=0.02)
            return cond()

        # Under way: a state past the first second of sim time (the start gate is open).
        stopped_at = -1.0
        if spin_until(lambda: stamps and stamps[-1] > 1.0):
            victim = _child(psutil.Process(proc.pid), 'guidance_node')
        if victim is not None:
            victim.send_signal(signal.SIGSTOP)
            stopped_at = stamps[-1]
            # Evidence of the stall: the sim says it waits (its lockstep_timeout has passed).
            spin_until(lambda: waiting)
            victim.send_signal(signal.SIGCONT)
            victim = None
        rc = proc.wait(timeout=HANG_S)
    finally:
        if victim is not None:
            victim.send_signal(signal.SIGCONT)
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        if context is not None:
            rclpy.try_shutdown(context=context)
    reader.join(timeout=10)
    err_reader.join(timeout=10)
    return Stalled(rc, ''.join(out), ''.join(err), stopped_at, bool(waiting))
