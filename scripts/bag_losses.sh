#!/usr/bin/env bash
# Count bag losses over N missions (tools/bag_losses.py; docs/bag_integrity.md).
# Usage: scripts/bag_losses.sh N [bag_losses options: --scenario, --loaded, --busy, --out]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
[ $# -ge 1 ] || { echo "usage: scripts/bag_losses.sh N [options]" >&2; exit 2; }
n="$1"; shift
exec "$root/scripts/with_env.sh" python "$root/tools/bag_losses.py" --runs "$n" "$@"
