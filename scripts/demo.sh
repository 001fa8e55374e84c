#!/usr/bin/env bash
# The main job: the paper's two scenarios end to end through the full ROS 2 suite (lockstep,
# DDS on this machine), both recorded to MCAP bags, then metrics and the overlaid figures.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${DEMO_OUT:-$root/out/demo-$(date +%Y%m%d-%H%M%S)}"
mkdir -p "$out/bags"
env="$root/scripts/with_env.sh"
for scenario in paper_straight paper_curved; do
  "$env" ros2 run ship_bringup run_mission --scenario "$scenario" \
    --bag "$out/bags/$scenario" --log-dir "$out/logs/$scenario"
done
"$env" ros2 run ship_lab analyze_bag "$out/bags/paper_straight" "$out/bags/paper_curved" \
  --replay --json "$out/metrics.json" --out "$out/figures" | tee "$out/metrics.txt"
echo "demo: output in $out (bags/, figures/, metrics.json, metrics.txt, logs/)"
