#!/usr/bin/env bash
# Style checks before a commit (the same as test/test_style.py); exits non-zero on a problem.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
.venv/bin/python -m flake8 src test tools/ros2
.venv/bin/python -m pydocstyle --config=.flake8 src test
