#!/usr/bin/env bash
# Replays a rosbag2 bag with its original timing (pushlearn_bag player; like `ros2 bag play`).
# Usage: scripts/play.sh BAG [--rate R] [--clock [HZ]] [--loop] [--remap FROM:=TO ...]
#                        [--topics T ...] [--delay S] [--ros-args ...]
set -eo pipefail
# shellcheck disable=SC1091
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/env.sh"
exec ros2 run pushlearn_bag player "$@"
