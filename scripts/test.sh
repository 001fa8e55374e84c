#!/usr/bin/env bash
# Every test: the packages' unit and node tests through colcon test, and the system tests in
# test/ with pytest, side by side. Fails when any test fails or when no test ran.
set -uo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
env="$root/scripts/with_env.sh"
status=0

# Three runs side by side (two cores; the system tests wait on processes and timers much of
# the time): the system tests in test/ (pytest-xdist, SYS_WORKERS workers, tests that share a
# module's mission kept on one worker: test/conftest.py), the mission, bag and laboratory
# packages (the longest package tests), and the other packages. Each colcon run has its own
# log base; the results go to build/<pkg>/ as usual.
# The system tests run niced (SYS_NICE, default 5): they are many processes that wait much of
# the time, the package runs two single processes that compute; at equal priority the
# scheduler's per-process shares starved the package runs (the mission package took 190 s
# beside them for 42 s of CPU alone) and they ended last. Niced, the three end together.
sys_log="$(mktemp)"
nice -n "${SYS_NICE:-5}" "$env" python -m pytest -q -p no:cacheprovider -n "${SYS_WORKERS:-3}" \
  --dist loadgroup test >"$sys_log" 2>&1 &
sys_pid=$!
heavy_pid=''
trap 'kill $sys_pid $heavy_pid 2>/dev/null; exit 130' INT TERM
test_args=(--base-paths src --return-code-on-test-failure --parallel-workers 1
  --event-handlers console_cohesion+ summary+ --pytest-args -q -p no:cacheprovider)
heavy=(ship_mission ship_bags ship_lab)
heavy_log="$(mktemp)"
"$env" colcon --log-base log/heavy test --packages-select "${heavy[@]}" \
  "${test_args[@]}" >"$heavy_log" 2>&1 &
heavy_pid=$!
"$env" colcon --log-base log test --packages-skip "${heavy[@]}" "${test_args[@]}" || status=1
wait "$heavy_pid" || status=1
cat "$heavy_log"
rm -f "$heavy_log"
summary="$("$env" colcon test-result --test-result-base build --all | tail -n 1)"
echo "colcon test-result: $summary"
pkg_total=$(sed -n 's/^Summary: \([0-9]*\) tests\?, \([0-9]*\) errors\?, \([0-9]*\) failures\?.*/\1/p' <<<"$summary")
pkg_bad=$(sed -n 's/^Summary: \([0-9]*\) tests\?, \([0-9]*\) errors\?, \([0-9]*\) failures\?.*/\2 \3/p' <<<"$summary" | awk '{print $1+$2}')
if [ -z "$pkg_total" ] || [ "$pkg_total" -eq 0 ]; then
  echo "test.sh: colcon test ran no test" >&2
  status=1; pkg_total=0; pkg_bad=${pkg_bad:-0}
fi

wait "$sys_pid"
rc=$?
[ "$rc" -eq 0 ] || status=1
cat "$sys_log"
last="$(grep -E '[0-9]+ (passed|failed)' "$sys_log" | tail -n 1)"
sys_pass=$(grep -oE '[0-9]+ passed' <<<"$last" | grep -oE '[0-9]+' || echo 0)
sys_fail=$(grep -oE '[0-9]+ failed' <<<"$last" | grep -oE '[0-9]+' || echo 0)
sys_err=$(grep -oE '[0-9]+ error' <<<"$last" | grep -oE '[0-9]+' || echo 0)
rm -f "$sys_log"
if [ "${sys_pass:-0}" -eq 0 ]; then
  echo "test.sh: the system tests ran no test" >&2
  status=1
fi
[ "${sys_fail:-0}" -eq 0 ] && [ "${sys_err:-0}" -eq 0 ] || status=1
passed=$(( pkg_total - pkg_bad + sys_pass ))
failed=$(( pkg_bad + sys_fail + sys_err ))
echo "package tests: $pkg_total run, $pkg_bad failed; system tests: $sys_pass passed, $((sys_fail + sys_err)) failed"
echo "$passed passed, $failed failed"
exit $status
