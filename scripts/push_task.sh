#!/usr/bin/env bash
# Runs the Push Task Simulation runner (thesis §5.2) against a running simulator and model node.
# Usage: scripts/push_task.sh [--ros-args ...]   (arguments are passed to the node unchanged)
# Example: scripts/push_task.sh --ros-args -p experiment:=fixed_training -p folds:=20 -p out:=out/fixed
set -eo pipefail
# shellcheck disable=SC1091
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/env.sh"
exec ros2 run pushlearn_models push_task_runner "$@"
