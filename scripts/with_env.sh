#!/usr/bin/env bash
# Run a command in the suite's environment: project venv, install/setup.bash, and DDS kept on
# this machine (LOCALHOST discovery, a domain id, a private log folder), unless already set.
set -eo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$root/.venv/bin/activate"
set +u
# shellcheck disable=SC1091
source "$root/install/setup.bash"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# LOCALHOST: Fast DDS listens on 127.0.0.1 only (config/dds; README, "DDS on the loopback"),
# unless a profile of the user's own is named. Other discovery ranges keep Fast DDS's defaults.
if [ "$ROS_AUTOMATIC_DISCOVERY_RANGE" = LOCALHOST ] && [ -z "${FASTDDS_DEFAULT_PROFILES_FILE:-}" ] \
    && [ -z "${FASTRTPS_DEFAULT_PROFILES_FILE:-}" ]; then
  export FASTDDS_DEFAULT_PROFILES_FILE="$root/config/dds/fastdds_localhost.xml"
  export FASTRTPS_DEFAULT_PROFILES_FILE="$FASTDDS_DEFAULT_PROFILES_FILE"
fi
if [ -z "${ROS_LOG_DIR:-}" ]; then
  export ROS_LOG_DIR="$(mktemp -d /tmp/vf-roslog.XXXXXX)"
fi
export RCUTILS_COLORIZED_OUTPUT=0
# A domain id of its own unless one is set: claimed like run_mission's (ship_common.domains: a
# flock per id in 10-101) and held by the command for its whole life.
if [ -z "${ROS_DOMAIN_ID:-}" ]; then
  exec python -m ship_common.domains "$@"
fi
exec "$@"
