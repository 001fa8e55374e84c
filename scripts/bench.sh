#!/usr/bin/env bash
# Benchmarks, printed as `name: value unit` lines.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exec "$root/scripts/with_env.sh" python -m ship_lab.bench "$@"
