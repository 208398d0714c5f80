#!/usr/bin/env bash
# Runs the model node (thesis §3.1): learns online, predicts, serves move_to_target.
# Usage: scripts/model.sh [--ros-args ...]   (arguments are passed to the node unchanged)
# Example: scripts/model.sh --ros-args -p model:=interaction -p preset:=thesis
set -eo pipefail
# shellcheck disable=SC1091
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/env.sh"
exec ros2 run pushlearn_models model_node "$@"
