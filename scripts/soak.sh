#!/usr/bin/env bash
# Runs the long load and soak tests (pytest marker `soak`, deselected by default): 10 minutes
# of the realtime graph with an overloaded model (memory at start and end) and 60 s of world
# states at 1 kHz to the recorder. Figures are printed (pytest -s); see RELIABILITY.md.
# Usage: scripts/soak.sh [pytest arguments, e.g. -k recorder]
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
cd "$ROOT"
exec python -m pytest -m soak -s -q --timeout=1200 tests/reliability "$@"
