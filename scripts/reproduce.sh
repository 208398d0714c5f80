#!/usr/bin/env bash
# All of thesis chapter 5 for both models through the ROS graph, evaluated offline meanwhile.
#
# Two graphs run side by side (one per core), each on its own private ROS_DOMAIN_ID. A graph
# keeps its simulator and model node running from one experiment to the next (they are
# restarted only for another scenario); every experiment (a job) gets its own recorder, so
# its own bag, and its own runner:
#   graph A (gating model):      two objects with and without the separating run (scenario
#                                two_blocks); then learning-curve fold 0 with live test runs,
#                                fixed training, move to target
#   graph B (interaction model): object-object (scenario object_object), learning-curve
#                                fold F/2 with live test runs, online variant, move to target
# and then both take the other learning-curve folds, C at a time, from one shared queue, so
# that they finish together.
# Move to target runs the exact protocol once per target (in the deterministic lock-step
# world its repetitions are one and the same run) and R repetitions with the start jittered
# by ±M (distinct runs).
# Every distinct run is recorded once: a fold's 30 training runs serve every N of the
# learning curve, and the test runs (identical in every fold of the deterministic lock-step
# world) are run live in one fold per graph. Each bag is listed in OUT/finished_bags as soon
# as its recorder has closed it; the offline evaluation (scripts/evaluate.sh --follow, at a
# lower priority than the graphs until they are done) evaluates it for every model right
# away and writes one report with figures when the last bag is in.
#
# Usage: scripts/reproduce.sh [--out DIR] [--folds F] [--repetitions R] [--jitter M]
#                             [--chunk C] [--only JOBS] [--hosts N]
#   --out DIR        output directory (default out/reproduce): report/, graph_a/, graph_b/
#   --folds F        learning-curve and object-object folds (default 20)
#   --repetitions R  jittered move-to-target repetitions per target (default 5)
#   --jitter M       their start jitter in m (default 0.005)
#   --chunk C        learning-curve folds per job of the shared queue (default 2)
#   --only JOBS      only these experiments (comma-separated: two_objects, learning_curve,
#                    fixed_training, online, move_to_target, object_object)
#   --hosts N        (root) the graphs on N >= 2 simulator+model host pairs, network
#                    namespaces on one test network, each pair on its own ROS_DOMAIN_ID:
#                    graph_a and graph_b on pairs 1 and 2, pairs 3..N take learning-curve folds
#                    from the shared queue too (graph_c, ...; scripts/lib/reproduce_hosts.sh)
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/reproduce"
FOLDS=20
REPETITIONS=5
JITTER=0.005
CHUNK=2
ONLY=""
HOSTS=""
while [ $# -gt 0 ]; do
  case "$1" in
    --out) OUT="${2:?--out needs a directory}"; shift 2 ;;
    --folds) FOLDS="${2:?--folds needs a number}"; shift 2 ;;
    --repetitions) REPETITIONS="${2:?--repetitions needs a number}"; shift 2 ;;
    --jitter) JITTER="${2:?--jitter needs metres}"; shift 2 ;;
    --chunk) CHUNK="${2:?--chunk needs a number}"; shift 2 ;;
    --only) ONLY="${2:?--only needs a list of experiments}"; shift 2 ;;
    --hosts) HOSTS="${2:?--hosts needs a number}"; shift 2 ;;
    -h|--help) sed -n '2,38p' "$0"; exit 0 ;;
    *) echo "reproduce.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
[[ "$FOLDS" =~ ^[1-9][0-9]*$ ]] || { echo "reproduce.sh: --folds must be >= 1" >&2; exit 2; }
[[ "$CHUNK" =~ ^[1-9][0-9]*$ ]] || { echo "reproduce.sh: --chunk must be >= 1" >&2; exit 2; }
[[ "$ONLY" =~ ^((two_objects|learning_curve|fixed_training|online|move_to_target|object_object),?)*$ ]] || {
  echo "reproduce.sh: --only takes two_objects, learning_curve, fixed_training, online," \
    "move_to_target, object_object" >&2; exit 2; }
[[ -z "$HOSTS" || "$HOSTS" =~ ^([2-9]|1[0-9]|2[0-6])$ ]] || {
  echo "reproduce.sh: --hosts must be 2..26 (a pair for each of graph_a and graph_b)" >&2; exit 2; }
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

"$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/lib/graph.sh"
SIM_HOST_ARGS=()
if [ -n "$HOSTS" ]; then
  # shellcheck disable=SC1091
  source "$ROOT/scripts/lib/reproduce_hosts.sh"
  GRAPH_TAG=reproduce
  reproduce_hosts_up "$HOSTS"
fi
rm -rf "$OUT"/graph_[a-z] "$OUT/report" "$OUT/logs"
SIM_NODE="$(graph_executable pushlearn_sim sim_node)"
MODEL_NODE="$(graph_executable pushlearn_models model_node)"
RECORDER="$(graph_executable pushlearn_bag recorder)"
PUSH_RUNNER="$(graph_executable pushlearn_models push_task_runner)"
TARGET_RUNNER="$(graph_executable pushlearn_models move_to_target_runner)"
FINISHED="$OUT/finished_bags"  # the bags recorded so far, for the evaluation
QUEUE="$OUT/learning_curve_queue"  # "FIRST COUNT" per line: learning-curve jobs not yet taken
: > "$FINISHED"

# use_scenario SCENARIO: this graph's simulator (and a model node) running SCENARIO.
use_scenario() {
  [ "${SCENARIO:-}" = "$1" ] && return 0
  graph_stop model
  graph_stop sim
  SCENARIO="$1"
  GRAPH_LOGS="$GRAPH_DIR/logs/$SCENARIO"
  graph_start sim "$SIM_NODE" --ros-args -p "scenario:=$SCENARIO" \
    "${GRAPH_SIM_WAITS_FOR_RECORDER[@]}" "${SIM_HOST_ARGS[@]}"
  graph_start model "$MODEL_NODE" --ros-args -p "model:=$MODEL" -p preset:=default \
    -p marker_rate:=5.0
}

selected() {  # selected NAME: whether --only leaves the job NAME in
  local experiment
  case "$1" in
    learning_curve_*) experiment=learning_curve ;;
    two_objects*) experiment=two_objects ;;
    move_to_target*) experiment=move_to_target ;;
    *) experiment="$1" ;;
  esac
  [ -z "$ONLY" ] || [[ ",$ONLY," == *",$experiment,"* ]]
}

# job NAME SCENARIO RUNNER [runner parameters...]: one experiment, recorded to NAME/bag.
job() {
  local name="$1" scenario="$2" runner="$3" started=$SECONDS params=() p
  shift 3
  selected "$name" || return 0
  for p in "$@"; do params+=(-p "$p"); done
  local dir="$GRAPH_DIR/$name"
  use_scenario "$scenario"
  mkdir -p "$dir"
  GRAPH_LOGS="$dir/logs"
  graph_say "$name: ${runner##*/} ($MODEL model, scenario $scenario)"
  graph_start recorder "$RECORDER" -a -o "$dir/bag" "${GRAPH_RECORDER_IN_LOOP[@]}"
  graph_wait_recording recorder 60 || return 1
  graph_start runner "$runner" --ros-args -p "out:=$dir" -p timeout:=30.0 "${params[@]}"
  if ! graph_wait runner; then
    graph_say "error: $name failed (log: $dir/logs/runner.log)"
    tail -n 5 "$dir/logs/runner.log" >&2
    return 1
  fi
  grep -h "folds in\|move_to_target: reached" "$dir/logs/runner.log" \
    | sed "s/^.*\]: /[$GRAPH_TAG] /" >&2 || true
  graph_stop recorder
  echo "$dir/bag" >> "$FINISHED"
  graph_say "$name: done after $(( SECONDS - started )) s"
}

learning_curve() {  # learning_curve FIRST COUNT TESTED: folds FIRST.., the first TESTED live
  job "learning_curve_$1" thesis "$PUSH_RUNNER" experiment:=learning_curve "folds:=$2" \
    "first_fold:=$1" "train_runs:=[30]" "tested_folds:=$3"
}

take_queued_folds() {  # prints "FIRST COUNT" of the next queued job, or nothing
  local line
  {
    flock 9
    line="$(head -n 1 "$QUEUE")"
    if [ -n "$line" ]; then sed -i 1d "$QUEUE"; fi
  } 9>> "$QUEUE.lock"
  echo "$line"
}

run_queue() {
  local chunk
  while chunk="$(take_queued_folds)" && [ -n "$chunk" ]; do
    # shellcheck disable=SC2086 # "FIRST COUNT"
    learning_curve $chunk 0
  done
}

start_graph() {  # start_graph TAG MODEL: a private domain and this graph's own processes
  GRAPH_TAG="$1" MODEL="$2" GRAPH_DIR="$OUT/$1"
  GRAPH_NAMES=()
  GRAPH_PIDS=()
  graph_domain && graph_install_traps
  if [ -n "$HOSTS" ]; then reproduce_hosts_place "$1"; fi
}

# The learning-curve folds without live tests, in jobs of up to CHUNK consecutive folds.
half=$(( (FOLDS + 1) / 2 ))
: > "$QUEUE"
first=-1 count=0
for ((fold = 0; fold <= FOLDS; fold++)); do
  if [ "$fold" = 0 ] || [ "$fold" = "$half" ] || [ "$fold" = "$FOLDS" ] \
      || [ "$count" = "$CHUNK" ]; then
    [ "$count" -gt 0 ] && echo "$first $count" >> "$QUEUE"
    first=-1 count=0
    { [ "$fold" = 0 ] || [ "$fold" = "$half" ] || [ "$fold" = "$FOLDS" ]; } && continue
  fi
  [ "$first" -lt 0 ] && first=$fold
  count=$(( count + 1 ))
done

graph_a() {
  start_graph graph_a gating
  job two_objects two_blocks "$PUSH_RUNNER" experiment:=two_objects
  job two_objects_separating two_blocks "$PUSH_RUNNER" experiment:=two_objects \
    separating_run:=true
  learning_curve 0 1 1
  job fixed_training thesis "$PUSH_RUNNER" experiment:=fixed_training
  job move_to_target thesis "$TARGET_RUNNER" repetitions:=1
  job move_to_target_jitter thesis "$TARGET_RUNNER" "repetitions:=$REPETITIONS" \
    "jitter:=$JITTER"
  run_queue
}
graph_b() {
  start_graph graph_b interaction
  job object_object object_object "$PUSH_RUNNER" experiment:=object_object "folds:=$FOLDS" \
    "train_runs:=[30]" tested_folds:=1
  if [ "$FOLDS" -gt "$half" ]; then
    learning_curve "$half" 1 1
  fi
  job online thesis "$PUSH_RUNNER" experiment:=online
  job move_to_target thesis "$TARGET_RUNNER" repetitions:=1
  job move_to_target_jitter thesis "$TARGET_RUNNER" "repetitions:=$REPETITIONS" \
    "jitter:=$JITTER"
  run_queue
}

GRAPH_TAG=reproduce
GRAPH_LOGS="$OUT/logs"
started=$SECONDS
graph_a & pid_a=$!
graph_b & pid_b=$!
pids_queue=()  # --hosts N: graph_c .. on pairs 3..N take queued folds only
for ((pair = 3; pair <= ${HOSTS:-2}; pair++)); do
  tag="graph_$(printf "\\x$(printf %x $((96 + pair)))")"
  { start_graph "$tag" gating && run_queue; } & pids_queue+=($!)
done
graph_start evaluation nice -n 10 "$ROOT/scripts/evaluate.sh" --follow "$FINISHED" --writer-pid $$ \
  --out "$OUT/report" --workers 2
tail -n +1 -F --pid="${GRAPH_PIDS[evaluation]}" "$GRAPH_LOGS/evaluation.log" 2>/dev/null \
  | sed -u 's/^\(\[evaluate\] \)*/[evaluate] /' >&2 &
stop_all() {
  kill -TERM "$pid_a" "$pid_b" "${pids_queue[@]}" 2>/dev/null || true
  wait "$pid_a" "$pid_b" "${pids_queue[@]}" 2>/dev/null || true
  graph_stop_all
}
trap 'graph_hold_signals; graph_say "interrupted: stopping both graphs and the evaluation"
      stop_all; exit 130' INT
trap 'graph_hold_signals; graph_say "terminated: stopping both graphs and the evaluation"
      stop_all; exit 143' TERM
trap 'graph_stop_all' EXIT
status=0
wait "$pid_a" || status=$?
wait "$pid_b" || status=$?
for pid in "${pids_queue[@]}"; do wait "$pid" || status=$?; done
[ "$status" = 0 ] || { graph_say "error: a graph failed (status $status)"; exit 1; }
graph_say "both graphs done after $(( SECONDS - started )) s; the evaluation takes both cores"
echo END >> "$FINISHED"
renice -n 0 -g "${GRAPH_PIDS[evaluation]}" > /dev/null 2>&1 || true
if ! graph_wait evaluation; then
  graph_say "error: the evaluation failed (log: $GRAPH_LOGS/evaluation.log)"
  exit 1
fi
wait
graph_say "done in $(( SECONDS - started )) s: $OUT/report/report.md"
