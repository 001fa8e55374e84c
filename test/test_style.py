"""Style as ament configures it: flake8 (99 columns, single quotes) and pep257 (D213)."""

import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TARGETS = ['src', 'test', 'tools/ros2']
# ament_pep257's default ignore list: summary on the second line (D213) is enforced.
PEP257_IGNORE = 'D100,D101,D102,D103,D104,D105,D106,D107,D203,D212,D404'


def test_flake8() -> None:
    proc = subprocess.run([sys.executable, '-m', 'flake8', *TARGETS], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 0, 'flake8 found problems:\n' + proc.stdout + proc.stderr


def test_pep257() -> None:
    proc = subprocess.run([sys.executable, '-m', 'pydocstyle', '--ignore=' + PEP257_IGNORE,
                           'src', 'test'], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, 'pep257 found problems:\n' + proc.stdout + proc.stderr
