#!/usr/bin/env bash
# The live view: starts the Foxglove WebSocket bridge (pushlearn_viz foxglove_bridge) on
# ws://127.0.0.1:8765, then scripts/demo.sh on the same private ROS_DOMAIN_ID. Open Foxglove
# (app, or the web app in a browser on this machine), "Open connection", Foxglove WebSocket,
# ws://127.0.0.1:8765: a 3D panel shows scene_markers and prediction_markers in the world
# frame (the bridge's /world_frame makes it the root), a Raw Messages panel world_state,
# prediction and model_status. The bridge stops with the demo (also on Ctrl-C).
#
# Usage: scripts/view.sh [--port PORT] [demo.sh arguments...]
#   --port PORT   the bridge's port (default 8765, 0 = any free one); it binds 127.0.0.1 only
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PORT=8765
if [ "${1:-}" = "--port" ]; then
  [ $# -ge 2 ] || { echo "view.sh: --port needs a number" >&2; exit 2; }
  PORT="$2"; shift 2
fi
case "${1:-}" in -h|--help) sed -n '2,10p' "$0"; exit 0 ;; esac

"$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
GRAPH_TAG=view
# shellcheck disable=SC1091
source "$ROOT/scripts/lib/graph.sh"
graph_domain
graph_install_traps
graph_start bridge "$(graph_executable pushlearn_viz foxglove_bridge)" \
  --ros-args -p host:=127.0.0.1 -p "port:=$PORT"
graph_wait_log bridge "serving" 60
graph_say "live view $(grep -o "on ws://[^ ]*" "$GRAPH_LOGS/bridge.log" | head -1) (bridge log: $GRAPH_LOGS/bridge.log)"
GRAPH_DOMAIN_ID="$ROS_DOMAIN_ID" "$ROOT/scripts/demo.sh" "$@"
