#!/usr/bin/env bash
# A check of a running pushlearn graph (simulator in realtime mode and model node, e.g.
# `ros2 launch pushlearn_bringup graph.launch.xml mode:=realtime`) written for ros2cli: it
# uses only ros2cli's syntax and output, so it runs unchanged on a system ROS 2 Jazzy and on
# the pip-only install's `ros2`. Records 6 s of /world_state into OUT_DIR/bag.
# Usage: ros2cli_script.sh OUT_DIR
set -euo pipefail
out="${1:?usage: ros2cli_script.sh OUT_DIR}"

# Each answer is read whole before it is searched (grep -q in a pipe may close it early).
nodes="$(ros2 node list)"
grep -qx /sim <<< "$nodes"
grep -qx /model <<< "$nodes"
grep -qx /world_state <<< "$(ros2 topic list)"
grep -qx "Type: pushlearn_msgs/msg/WorldState" <<< "$(ros2 topic info /world_state)"
ros2 topic echo --once /world_state pushlearn_msgs/msg/WorldState > "$out/world_state.yaml"
grep -q "frame_id: world" "$out/world_state.yaml"
test "$(ros2 param get /sim mode)" = "String value is: realtime"
grep -q "^std_msgs/Header header" <<< "$(ros2 interface show pushlearn_msgs/msg/WorldState)"
status=0
timeout -s INT 6 ros2 bag record -o "$out/bag" /world_state > "$out/record.log" 2>&1 || status=$?
test "$status" -eq 124  # stopped by timeout's SIGINT
info="$(ros2 bag info "$out/bag")"
grep "Topic: /world_state " <<< "$info"
echo "ros2cli script passed"
