#!/usr/bin/env bash
# Benchmarks, printed as `name: value unit` lines (tools/bench/bench.py; docs/benchmarks.md).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exec "$root/scripts/with_env.sh" python "$root/tools/bench/bench.py" "$@"
