#!/usr/bin/env bash
# All of thesis chapter 5 for both models through the ROS graph, then the offline evaluation.
#
# Two graphs run side by side (one per core), each on its own private ROS_DOMAIN_ID and each
# a chain of jobs; a job starts the simulator, a model node, a recorder and a runner as
# separate `ros2 run` processes and stops them when the runner is done:
#   graph A (gating model):      learning curve folds 0..F/2-1, fixed training, two objects
#                                (with and without the separating run), move to target
#   graph B (interaction model): learning curve folds F/2..F-1, online variant, move to target
# Move to target runs the exact protocol once per target (in the deterministic lock-step
# world its repetitions are one and the same run) and R repetitions with the start jittered
# by ±M (distinct runs).
# Every distinct run is recorded once: a fold's 30 training runs serve every N of the
# learning curve, and the test runs (identical in every fold of the deterministic lock-step
# world) are run live in the first fold of each graph. The bags are then evaluated offline
# for every model (scripts/evaluate.sh) into one report with figures.
#
# Usage: scripts/reproduce.sh [--out DIR] [--folds F] [--repetitions R] [--jitter M]
#   --out DIR        output directory (default out/reproduce): report/, graph_a/, graph_b/
#   --folds F        learning-curve folds (default 20)
#   --repetitions R  jittered move-to-target repetitions per target (default 5)
#   --jitter M       their start jitter in m (default 0.005)
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/reproduce"
FOLDS=20
REPETITIONS=5
JITTER=0.005
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT="${2:?--out needs a directory}"; shift 2 ;;
    --folds) FOLDS="${2:?--folds needs a number}"; shift 2 ;;
    --repetitions) REPETITIONS="${2:?--repetitions needs a number}"; shift 2 ;;
    --jitter) JITTER="${2:?--jitter needs metres}"; shift 2 ;;
    -h|--help) sed -n '2,24p' "$0"; exit 0 ;;
    *) echo "reproduce.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$FOLDS" =~ ^[1-9][0-9]*$ ]] || { echo "reproduce.sh: --folds must be >= 1" >&2; exit 2; }
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

"$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/lib/graph.sh"
rm -rf "$OUT/graph_a" "$OUT/graph_b" "$OUT/report"

# job DIR SCENARIO MODEL RUNNER [runner parameters...]: one experiment in this graph.
job() {
  local dir="$1" scenario="$2" model="$3" runner="$4"; shift 4
  local params=() p
  for p in "$@"; do params+=(-p "$p"); done
  mkdir -p "$dir"
  GRAPH_LOGS="$dir/logs"
  graph_say "${dir##*/}: $runner (${model} model, scenario ${scenario})"
  graph_start sim ros2 run pushlearn_sim sim_node --ros-args -p "scenario:=$scenario"
  graph_start model ros2 run pushlearn_models model_node --ros-args -p "model:=$model" \
    -p preset:=default -p marker_rate:=5.0
  graph_start recorder ros2 run pushlearn_bag recorder -a -o "$dir/bag"
  graph_wait_log recorder "Recording to" 60
  graph_start runner ros2 run pushlearn_models "$runner" --ros-args -p "out:=$dir" \
    -p timeout:=30.0 "${params[@]}"
  if ! graph_wait runner; then
    graph_say "error: ${dir##*/} failed (log: $dir/logs/runner.log)"
    tail -n 5 "$dir/logs/runner.log" >&2
    return 1
  fi
  grep -h "folds in\|move_to_target: reached" "$dir/logs/runner.log" \
    | sed "s/^.*\]: /[$GRAPH_TAG] /" >&2 || true
  graph_stop recorder
  graph_stop_all
}

half=$(( (FOLDS + 1) / 2 ))
graph_a() {
  GRAPH_TAG=graph_a
  graph_domain && graph_install_traps
  local d="$OUT/graph_a"
  job "$d/learning_curve" thesis gating push_task_runner experiment:=learning_curve \
    "folds:=$half" first_fold:=0 "train_runs:=[30]" tested_folds:=1
  job "$d/fixed_training" thesis gating push_task_runner experiment:=fixed_training
  job "$d/two_objects" two_blocks gating push_task_runner experiment:=two_objects
  job "$d/two_objects_separating" two_blocks gating push_task_runner \
    experiment:=two_objects separating_run:=true
  job "$d/move_to_target" thesis gating move_to_target_runner repetitions:=1
  job "$d/move_to_target_jitter" thesis gating move_to_target_runner \
    "repetitions:=$REPETITIONS" "jitter:=$JITTER"
}
graph_b() {
  GRAPH_TAG=graph_b
  graph_domain && graph_install_traps
  local d="$OUT/graph_b"
  if [ "$FOLDS" -gt "$half" ]; then
    job "$d/learning_curve" thesis interaction push_task_runner experiment:=learning_curve \
      "folds:=$(( FOLDS - half ))" "first_fold:=$half" "train_runs:=[30]" tested_folds:=1
  fi
  job "$d/online" thesis interaction push_task_runner experiment:=online
  job "$d/move_to_target" thesis interaction move_to_target_runner repetitions:=1
  job "$d/move_to_target_jitter" thesis interaction move_to_target_runner \
    "repetitions:=$REPETITIONS" "jitter:=$JITTER"
}

GRAPH_TAG=reproduce
started=$(date +%s)
graph_a & pid_a=$!
graph_b & pid_b=$!
stop_graphs() { kill -TERM "$pid_a" "$pid_b" 2>/dev/null || true; wait "$pid_a" "$pid_b" 2>/dev/null || true; }
trap 'graph_say "interrupted: stopping both graphs"; stop_graphs; exit 130' INT
trap 'graph_say "terminated: stopping both graphs"; stop_graphs; exit 143' TERM
status=0
wait "$pid_a" || status=$?
wait "$pid_b" || status=$?
[ "$status" = 0 ] || { graph_say "error: a graph failed (status $status)"; exit 1; }
graph_say "both graphs done after $(( $(date +%s) - started )) s; evaluating the bags offline"
mapfile -t bags < <(find "$OUT/graph_a" "$OUT/graph_b" -mindepth 2 -maxdepth 2 -name bag -type d | sort)
"$ROOT/scripts/evaluate.sh" "${bags[@]}" --out "$OUT/report" --workers 2
graph_say "done in $(( $(date +%s) - started )) s: $OUT/report/report.md"
