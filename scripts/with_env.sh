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
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( (RANDOM % 90) + 10 ))}"
if [ -z "${ROS_LOG_DIR:-}" ]; then
  export ROS_LOG_DIR="$(mktemp -d /tmp/vf-roslog.XXXXXX)"
fi
export RCUTILS_COLORIZED_OUTPUT=0
exec "$@"
