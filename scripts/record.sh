#!/usr/bin/env bash
# Records ROS 2 topics into a rosbag2 MCAP bag (pushlearn_bag recorder; like `ros2 bag record`).
# Usage: scripts/record.sh [-a | TOPIC ...] [-e REGEX] [-o DIR] [--compression zstd|lz4|none]
#                          [--ros-args ...]
# Example: scripts/record.sh -a -o runs/push_001
set -eo pipefail
# shellcheck disable=SC1091
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/env.sh"
exec ros2 run pushlearn_bag recorder "$@"
