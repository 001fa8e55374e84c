"""Style as ament configures it: flake8 (99 columns, single quotes) and pep257 (D213)."""

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGETS = ['src', 'test', 'tools/ros2', 'tools/bench', 'tools/bag_losses.py']
# The pep257 settings (ament_pep257's ignore list) live in .flake8's [pydocstyle] section.
CONFIG = os.path.join(ROOT, '.flake8')


def test_flake8() -> None:
    proc = subprocess.run([sys.executable, '-m', 'flake8', *TARGETS], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 0, 'flake8 found problems:\n' + proc.stdout + proc.stderr


def test_pep257() -> None:
    proc = subprocess.run([sys.executable, '-m', 'pydocstyle', '--config=' + CONFIG,
                           'src', 'test'], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, 'pep257 found problems:\n' + proc.stdout + proc.stderr
