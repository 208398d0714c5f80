#!/usr/bin/env bash
# Runs the Move to Target runner (thesis §5.3) against a running simulator and model node.
# Usage: scripts/move_to_target.sh [--ros-args ...]   (arguments are passed to the node unchanged)
# Example: scripts/move_to_target.sh --ros-args -p repetitions:=5 -p jitter:=0.005 -p out:=out/mtt
set -eo pipefail
# shellcheck disable=SC1091
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/env.sh"
exec ros2 run pushlearn_models move_to_target_runner "$@"
