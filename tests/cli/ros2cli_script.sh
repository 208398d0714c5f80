#!/usr/bin/env bash
# A check of a running pushlearn graph (simulator in realtime mode and model node, e.g.
# `ros2 launch pushlearn_bringup graph.launch.xml mode:=realtime`) written for ros2cli: it
# uses only ros2cli's syntax and output, so it runs unchanged on a system ROS 2 Jazzy and on
# the pip-only install's `ros2`. Records about 2 s of /world_state into OUT_DIR/bag.
# Usage: ros2cli_script.sh OUT_DIR
set -euo pipefail
trap 'echo "ros2cli_script.sh: line $LINENO failed: $BASH_COMMAND" >&2' ERR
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
# Record until the recorder has subscribed and 2 s more, then stop it with SIGTERM (a
# background job of a script ignores SIGINT); both recorders close the bag on SIGTERM.
ros2 bag record -o "$out/bag" /world_state > "$out/record.log" 2>&1 &
recorder=$!
trap 'kill -TERM "$recorder" 2>/dev/null || true' EXIT  # also when a step below fails
for _ in $(seq 1200); do  # up to 120 s: start-up and discovery on a loaded machine
  grep -q "Subscribed to topic '/world_state'" "$out/record.log" && break
  kill -0 "$recorder"
  sleep 0.1
done
grep -q "Subscribed to topic '/world_state'" "$out/record.log"
sleep 2
kill -TERM "$recorder"
wait "$recorder"
info="$(ros2 bag info "$out/bag")"
grep "Topic: /world_state " <<< "$info"
echo "ros2cli script passed"
