#!/usr/bin/env bash
# Soak the suite: run .ci/run on N fresh clones of the current branch's HEAD, one after another,
# and print pass/fail and the wall time of each run, then the count (docs/bag_integrity.md).
# Usage: scripts/soak.sh N [--hog] [--keep]
#   --hog   keep one core busy (one busy loop) for the whole soak, as another user would
#   --keep  keep the clones (default: a passing clone is removed, a failing one kept)
# Exit status: 0 when every run passed, 1 otherwise, 2 for bad arguments.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
usage() { echo "usage: scripts/soak.sh N [--hog] [--keep]" >&2; exit 2; }
[ $# -ge 1 ] || usage
n="$1"; shift
[[ "$n" =~ ^[1-9][0-9]{0,3}$ ]] || { echo "soak: N must be a whole number 1-9999, got '$n'" >&2; exit 2; }
hog=0; keep=0
for a in "$@"; do
  case "$a" in
    --hog) hog=1 ;;
    --keep) keep=1 ;;
    *) echo "soak: unknown option '$a'" >&2; usage ;;
  esac
done
head="$(git -C "$root" rev-parse HEAD)" || { echo "soak: $root is not a git checkout" >&2; exit 2; }
branch="$(git -C "$root" rev-parse --abbrev-ref HEAD)"
if [ -n "$(git -C "$root" status --porcelain --untracked-files=no)" ]; then
  echo "soak: note: uncommitted changes in $root are not soaked (clones take HEAD $head)" >&2
fi
base="$(mktemp -d /tmp/vf-soak.XXXXXX)"
hog_pid=''
cleanup() {
  if [ -n "$hog_pid" ]; then kill "$hog_pid" 2>/dev/null; wait "$hog_pid" 2>/dev/null; fi
  hog_pid=''
}
trap cleanup EXIT
trap 'cleanup; exit 130' INT TERM
if [ "$hog" -eq 1 ]; then
  ( trap 'exit 0' TERM; while :; do :; done ) &
  hog_pid=$!
fi
echo "soak: $n run(s) of .ci/run on fresh clones of $branch at ${head:0:12}$([ "$hog" -eq 1 ] && echo ", one core loaded (busy loop pid $hog_pid)"); clones in $base"
pass=0; fail=0
for i in $(seq 1 "$n"); do
  dir="$base/run-$i"
  t0=$(date +%s.%N)
  if ! git clone --quiet --no-hardlinks "$root" "$dir" >"$base/run-$i.log" 2>&1 \
      || ! git -C "$dir" checkout --quiet "$head" >>"$base/run-$i.log" 2>&1; then
    echo "run $i/$n: FAIL (clone failed; $base/run-$i.log)"
    fail=$((fail + 1)); continue
  fi
  # A fresh environment: no ROS_DOMAIN_ID, log folder or venv of the caller's.
  env -u ROS_DOMAIN_ID -u ROS_LOG_DIR -u VIRTUAL_ENV -u AMENT_PREFIX_PATH -u PYTHONPATH \
    -u COLCON_PREFIX_PATH "$dir/.ci/run" >>"$base/run-$i.log" 2>&1
  rc=$?
  t1=$(date +%s.%N)
  secs=$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.0f", b - a }')
  summary="$(grep -E '^[0-9]+ passed, [0-9]+ failed' "$base/run-$i.log" | tail -n 1)"
  timing="$(grep -E '^ci: set-up ' "$base/run-$i.log" | tail -n 1 | sed 's/^ci: //; s/, exit [0-9]*$//')"
  [ -z "$timing" ] || summary="$summary; $timing"
  # A run passes when .ci/run exits 0 AND its closing line counts no failure (either alone
  # could hide a bug in the test script).
  if [ "$rc" -eq 0 ] && [ -n "$summary" ] && ! grep -qE ', [1-9][0-9]* failed' <<<"$summary"; then
    pass=$((pass + 1))
    echo "run $i/$n: pass in ${secs} s (${summary:-no summary})"
    [ "$keep" -eq 1 ] || rm -rf "$dir"
  else
    fail=$((fail + 1))
    echo "run $i/$n: FAIL (exit $rc) in ${secs} s (${summary:-no summary}); log $base/run-$i.log"
    grep -E '^(FAILED|ERROR) ' "$base/run-$i.log" | head -n 10 | sed 's/^/    /'
  fi
done
echo "soak: $pass of $n passed, $fail failed"
[ "$fail" -eq 0 ]
