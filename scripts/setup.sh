#!/usr/bin/env bash
# Idempotent set-up: project venv with pinned packages, the minimal `ros2` front end, colcon build
# (the Python packages and the interface packages, see scripts/patch_ros_cmake.py).
# Usage: scripts/setup.sh [--no-build]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
venv="$root/.venv"
py="${PYTHON:-}"
if [ -z "$py" ]; then
  for cand in python3.11 python3; do
    if command -v "$cand" >/dev/null 2>&1; then py="$cand"; break; fi
  done
fi
if [ ! -x "$venv/bin/python" ]; then
  echo "setup: creating $venv with $($py --version 2>&1)"
  "$py" -m venv "$venv"
fi
stamp="$venv/.requirements.sha256"
want="$(sha256sum requirements.txt | cut -d' ' -f1)"
if [ ! -f "$stamp" ] || [ "$(cat "$stamp")" != "$want" ]; then
  echo "setup: installing pinned requirements"
  "$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r requirements.txt
  echo "$want" > "$stamp"
fi
# Foxglove's own parsers for the bag check (tools/bagcheck), pinned by its package-lock.json.
if command -v npm >/dev/null 2>&1 && command -v node >/dev/null 2>&1; then
  lock="tools/bagcheck/package-lock.json"
  npm_stamp="tools/bagcheck/node_modules/.lock.sha256"
  if [ ! -f "$npm_stamp" ] || [ "$(cat "$npm_stamp")" != "$(sha256sum "$lock" | cut -d' ' -f1)" ]; then
    echo "setup: installing tools/bagcheck (npm ci)"
    (cd tools/bagcheck && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
    sha256sum "$lock" | cut -d' ' -f1 > "$npm_stamp"
  fi
else
  echo "setup: node/npm not found: the Foxglove bag check (tools/bagcheck) is skipped"
fi
# The minimal `ros2` front end (ros2 run); it defers to a real ros2cli when one is installed.
install -m 0755 tools/ros2 "$venv/bin/ros2"
# The build is skipped when nothing under src/ or config/ changed since the last one (a file's or a
# folder's mtime: an edit, a new or a removed file), so that `make test` on a built tree starts
# its tests at once; VF_FORCE_BUILD=1 builds anyway.
build_stamp="install/.vf-build-stamp"
if [ "${1:-}" != "--no-build" ]; then
  if [ -z "${VF_FORCE_BUILD:-}" ] && [ -f "$build_stamp" ] \
      && [ -z "$(find src config requirements.txt -newer "$build_stamp" -print -quit)" ]; then
    echo "setup: install/ is up to date with src/ and config/ (colcon build skipped)"
  else
    mkdir -p log
    # shellcheck disable=SC1091
    source "$venv/bin/activate"
    mkdir -p install && touch "$build_stamp.new"
    # The interface packages (ament_cmake + rosidl) find the wheels' CMake files through these
    # (a sourced ROS install, if any, stays first); the wheels' exports name their builder's
    # include folders, which scripts/patch_ros_cmake.py points at this venv's.
    export AMENT_PREFIX_PATH="${AMENT_PREFIX_PATH:+$AMENT_PREFIX_PATH:}$venv"
    export CMAKE_PREFIX_PATH="${CMAKE_PREFIX_PATH:+$CMAKE_PREFIX_PATH:}$venv"
    "$venv/bin/python" scripts/patch_ros_cmake.py "$venv"
    # src/tf2_msgs stands in for tf2_msgs where there is none: a sourced ROS install's own
    # (found in its ament index, outside this workspace) is used instead, and the stand-in is
    # neither built nor left in install/, where it would shadow the real one.
    skip=()
    for p in ${AMENT_PREFIX_PATH//:/ }; do
      case "$p" in "$root"/install*) continue ;; esac
      if [ -f "$p/share/ament_index/resource_index/packages/tf2_msgs" ]; then
        echo "setup: tf2_msgs from $p (the stand-in in src/tf2_msgs is not built)"
        skip=(--packages-skip tf2_msgs); rm -rf install/tf2_msgs build/tf2_msgs; break
      fi
    done
    # colcon copies modules into build/ and install/ but never deletes one: a module moved or
    # removed under src/ would stay importable there. The Python package folders are built
    # afresh, and a package no longer under src/ leaves install/.
    for dir in install/*/; do
      pkg="$(basename "$dir")"
      [ -f "src/$pkg/package.xml" ] || rm -rf "install/$pkg" "build/$pkg"
    done
    for xml in src/*/package.xml; do
      pkg="$(basename "$(dirname "$xml")")"
      rm -rf "build/$pkg/build" install/"$pkg"/lib/python3*/site-packages/"$pkg"
    done
    colcon --log-base log build --base-paths src --event-handlers console_cohesion- summary- \
      "${skip[@]}" > log/colcon-build.txt 2>&1 \
      || { cat log/colcon-build.txt; exit 1; }
    mv "$build_stamp.new" "$build_stamp"     # the time the build started: a later edit counts
    echo "setup: colcon build ok ($(ls install | grep -cv -E '\.(sh|bash|zsh|ps1|py|dsv)$|COLCON_IGNORE') packages in install/)"
  fi
fi
