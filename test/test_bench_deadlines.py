"""The benchmark's waits end: a dead child and a passed deadline are reported (issue 15)."""

import os
import sys
import time

import pytest

from ship_bringup import processes

# The benchmark is a developer tool in tools/bench, not an installed module.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))),
                                'tools', 'bench'))
from bench import _spin_until, BenchError  # noqa: E402


class _NoSpin:
    def spin_once(self, timeout_sec=None):
        time.sleep(min(timeout_sec or 0.0, 0.01))


def test_a_dead_child_ends_the_wait_with_its_name_and_code(tmp_path):
    child = processes.start('ship_sim', [sys.executable, '-c', 'print("bye"); exit(3)'],
                            {}, str(tmp_path))
    child.proc.wait()
    try:
        with pytest.raises(BenchError, match='ship_sim exited with code 3 while waiting for '
                           'first state; last output:\nbye'):
            _spin_until(_NoSpin(), lambda: False, [child], time.monotonic() + 600.0,
                        'first state')
    finally:
        processes.stop([child])


def test_a_passed_deadline_ends_the_wait():
    with pytest.raises(BenchError, match='no end of the mission before the deadline'):
        _spin_until(_NoSpin(), lambda: False, [], time.monotonic() - 1.0, 'end of the mission')


def test_a_true_condition_returns_at_once():
    _spin_until(_NoSpin(), lambda: True, [], time.monotonic() - 1.0, 'x')
