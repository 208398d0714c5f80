#!/usr/bin/env bash
# pushlearn's main job: a short Push Task Simulation (thesis §5.2) through the ROS graph.
# Starts the simulator, the gating model, a recorder and the push-task runner as separate
# `ros2 run` processes on a private ROS_DOMAIN_ID (loopback only), runs 5 training and the
# 21 test runs, stops every process it started (also on Ctrl-C / SIGTERM), then evaluates the
# bag offline into a report with figures.
#
# Usage: scripts/demo.sh [--out DIR] [--ros-args ...]
#   --out DIR    output directory (default: out/demo): bag/, results.json (live predictions),
#                report/ (report.md, results.json, figures), logs/
#   --ros-args   passed on to the model node, e.g. --ros-args -p preset:=thesis
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/demo"
MODEL_ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) [ $# -ge 2 ] || { echo "demo.sh: --out needs a directory" >&2; exit 2; }
           OUT="$2"; shift 2 ;;
    --ros-args) shift; MODEL_ARGS=("$@"); break ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "demo.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

"$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
GRAPH_TAG=demo
GRAPH_LOGS="$OUT/logs"
# shellcheck disable=SC1091
source "$ROOT/scripts/lib/graph.sh"
graph_domain
graph_install_traps
rm -rf "$OUT/bag" "$OUT/logs" "$OUT/report" "$OUT/results.json"
started=$(date +%s)
graph_say "ROS_DOMAIN_ID=$ROS_DOMAIN_ID, output in $OUT"

graph_start sim ros2 run pushlearn_sim sim_node --ros-args "${GRAPH_SIM_WAITS_FOR_RECORDER[@]}"
graph_start model ros2 run pushlearn_models model_node --ros-args -p model:=gating \
  -p preset:=default "${MODEL_ARGS[@]}"
graph_start recorder ros2 run pushlearn_bag recorder -a -o "$OUT/bag" \
  "${GRAPH_RECORDER_IN_LOOP[@]}"
graph_wait_recording recorder 30
graph_start runner ros2 run pushlearn_models push_task_runner --ros-args \
  -p experiment:=learning_curve -p folds:=1 -p "train_runs:=[5]" -p "out:=$OUT"
graph_say "running 5 training + 21 test runs (log: $GRAPH_LOGS/runner.log)"
if ! graph_wait runner; then
  graph_say "error: the push-task runner failed"; tail -n 20 "$GRAPH_LOGS/runner.log" >&2
  exit 1
fi
grep -h "N=5\|folds in" "$GRAPH_LOGS/runner.log" | sed 's/^.*\]: /[demo] /' >&2 || true
graph_stop recorder
graph_stop_all
graph_say "graph finished after $(( $(date +%s) - started )) s; evaluating the bag offline"
"$ROOT/scripts/evaluate.sh" "$OUT/bag" --out "$OUT/report" --n 5 --workers 2
graph_say "done in $(( $(date +%s) - started )) s: $OUT/report/report.md"
