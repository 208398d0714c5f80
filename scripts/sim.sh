#!/usr/bin/env bash
# Starts the pushlearn simulator node (pushlearn_sim/sim_node, thesis §5.1).
# Extra arguments go to the node, e.g.:
#   scripts/sim.sh --ros-args -p mode:=realtime -p scenario:=two_blocks
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
exec ros2 run pushlearn_sim sim_node "$@"
