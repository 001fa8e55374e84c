#!/usr/bin/env bash
# The main job: the paper's two scenarios end to end, metrics printed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${DEMO_OUT:-$root/out/demo-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$out"
"$root/scripts/with_env.sh" python -m mission_tools.batch paper_straight paper_curved \
  --json "$out/metrics.json"
echo "demo: output in $out"
