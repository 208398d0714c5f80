#!/usr/bin/env bash
# demo.sh's push task with every node on its own network host: Linux network namespaces
# pl<PID>-sim, -model, -rec and -runner (PID: this script's, so that runs beside each other do
# not meet; 198.18.0.1-4/24, the benchmarking range) joined by veth pairs to a bridge in
# pl<PID>-switch. sim_node, model_node, the recorder (in the loop) and the
# push-task runner run one per host and talk DDS over the test network only
# (ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET inside the namespaces, whose only interfaces are
# loopback and their veth; Fast DDS's UDPv4 transport only, so that no sample can take a
# shared-memory path beside the links). 5 training and 21 test runs, then
# the bag is evaluated like demo.sh. Needs root; nothing is added to the root namespace's
# interfaces or routes, and the hosts are removed at the end, also on Ctrl-C or failure (and
# at the start, those a killed run left: scripts/lib/netns.sh).
#
# Usage: sudo scripts/multihost.sh [--out DIR] [--faults] [--round-trip]
#   --out DIR   output directory (default: out/multihost): bag/, results.json, report/,
#               logs/, multihost.json (scripts/lib/multihost_audit.py: the bag's counts, the
#               faults' figures, the RTPS captures), faults.tsv
#   --faults    mid-experiment: the model host's cable pulled for 2 s (training run 2), the
#               recorder host's for 2 s (training run 4), the simulator host's egress limited
#               to 256 kbit/s (tc tbf) for 3 s (test run 7)
#   --round-trip  first, the DDS round trip (scripts/bench/bench_dds_round_trip.py, 2,000
#               messages) from the sim host to the model host and, as the reference, within
#               the sim host (its loopback): round_trip_model.json, round_trip_sim.json
# During the run every interface of the root namespace and of the switch is captured
# (scripts/lib/rtps_count.py): one RTPS packet of the graph's participants (by GUID prefix, as
# seen on the switch) in the root namespace, none on the switch, or a capture that misses its
# own control packet fails the run.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/multihost"
FAULTS=0
ROUND_TRIP=0
while [ $# -gt 0 ]; do
  case "$1" in
    --out) [ $# -ge 2 ] || { echo "multihost.sh: --out needs a directory" >&2; exit 2; }
           OUT="$2"; shift 2 ;;
    --faults) FAULTS=1; shift ;;
    --round-trip) ROUND_TRIP=1; shift ;;
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
    *) echo "multihost.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
if [ "$(id -u)" -ne 0 ]; then
  echo "multihost.sh: needs root to create network namespaces (run it with sudo)" >&2
  exit 1
fi
for tool in ip tc; do
  command -v "$tool" > /dev/null || { echo "multihost.sh: '$tool' (iproute2) not found" >&2; exit 1; }
done
mkdir -p "$OUT"
OUT="$(cd "$OUT" && pwd)"

"$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
GRAPH_TAG=multihost
GRAPH_LOGS="$OUT/logs"
# shellcheck disable=SC1091
source "$ROOT/scripts/lib/graph.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/lib/netns.sh"
graph_domain
export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET FASTDDS_BUILTIN_TRANSPORTS=UDPv4
PYTHON="$(command -v python)"
BANDWIDTH_LIMIT=256kbit

netns_for_this_run
GRAPH_AFTER_STOP=netns_remove_saying
graph_install_traps
rm -rf "$OUT/bag" "$OUT/logs" "$OUT/report" "$OUT/results.json" "$OUT/multihost.json" \
  "$OUT/faults.tsv" "$OUT"/rtps_*.json "$OUT"/round_trip_*.json
started=$(date +%s)
netns_switch
netns_host sim 198.18.0.1
netns_host model 198.18.0.2
netns_host rec 198.18.0.3
netns_host runner 198.18.0.4
graph_say "hosts $(netns_names | xargs) on 198.18.0.0/24; ROS_DOMAIN_ID=$ROS_DOMAIN_ID, output in $OUT"

graph_start capture_root "$PYTHON" "$ROOT/scripts/lib/rtps_count.py" \
  --domain "$ROS_DOMAIN_ID" --out "$OUT/rtps_root.json" --parent "$$"
graph_start capture_switch ip netns exec "$NETNS_SWITCH" "$PYTHON" \
  "$ROOT/scripts/lib/rtps_count.py" --domain "$ROS_DOMAIN_ID" --out "$OUT/rtps_switch.json" \
  --parent "$$"
graph_wait_log capture_root "capturing" 30
graph_wait_log capture_switch "capturing" 30

on_host() {  # on_host HOST NAME CMD...: graph_start NAME on the test host HOST
  local host="$1" name="$2"; shift 2
  graph_start "$name" ip netns exec "${NETNS_PREFIX}$host" "$@"
}

round_trip() {  # round_trip HOST: from the sim host to an echo on HOST
  local host="$1" bench="$ROOT/scripts/bench/bench_dds_round_trip.py"
  on_host "$host" "echo_$host" "$PYTHON" "$bench" echo --seconds 300
  graph_wait_log "echo_$host" "echoing" 30
  ip netns exec "${NETNS_PREFIX}sim" "$PYTHON" "$bench" ping > "$OUT/round_trip_$host.json"
  graph_stop "echo_$host"
  graph_say "DDS round trip sim -> $host: $(cat "$OUT/round_trip_$host.json")"
}
if [ "$ROUND_TRIP" = 1 ]; then
  round_trip model
  round_trip sim
fi

# command_timeout 0 (wait for a command however long): across the hosts discovery took up to
# 2.5 s on the loaded host, and meanwhile the simulator's default 1 s timeout stepped run 0
# (before the runner's first reset) with zero velocity, which left the results 1e-14 apart
# from demo.sh's.
on_host sim sim ros2 run pushlearn_sim sim_node --ros-args "${GRAPH_SIM_WAITS_FOR_RECORDER[@]}" \
  -p command_timeout:=0.0
on_host model model ros2 run pushlearn_models model_node --ros-args -p model:=gating \
  -p preset:=default
on_host rec recorder ros2 run pushlearn_bag recorder -a -o "$OUT/bag" "${GRAPH_RECORDER_IN_LOOP[@]}"
graph_wait_recording recorder 60
on_host runner runner ros2 run pushlearn_models push_task_runner --ros-args \
  -p experiment:=learning_curve -p folds:=1 -p "train_runs:=[5]" -p "out:=$OUT"
graph_say "running 5 training + 21 test runs across the hosts (log: $GRAPH_LOGS/runner.log)"

wait_for_run() {  # until the simulator has started run $1; fails if the runner ended first
  while ! grep -qF "run $1 started" "$GRAPH_LOGS/sim.log"; do
    graph_alive runner || { graph_say "error: the runner ended before run $1"; return 1; }
    sleep 0.02
  done
}

timed_fault() {  # timed_fault NAME SECONDS "ON COMMAND" "OFF COMMAND"; appends to faults.tsv
  local name="$1" seconds="$2" on="$3" off="$4" start
  start=$(date +%s.%N)
  $on  # word-split on purpose: a command and its arguments
  sleep "$seconds"
  $off
  echo "$name $start $(date +%s.%N)" >> "$OUT/faults.tsv"
  graph_say "fault $name: $seconds s ($on; then $off)"
}

if [ "$FAULTS" = 1 ]; then
  wait_for_run 2
  timed_fault model_cable 2 "netns_cable model down" "netns_cable model up"
  wait_for_run 4
  timed_fault recorder_cable 2 "netns_cable rec down" "netns_cable rec up"
  wait_for_run 7
  timed_fault sim_bandwidth 3 "netns_limit sim $BANDWIDTH_LIMIT" "netns_unlimit sim"
fi
if ! graph_wait runner; then
  graph_say "error: the push-task runner failed"; tail -n 20 "$GRAPH_LOGS/runner.log" >&2
  exit 1
fi
grep -h "N=5\|folds in" "$GRAPH_LOGS/runner.log" | sed 's/^.*\]: /[multihost] /' >&2 || true
sim_tx_bytes=$(ip netns exec "${NETNS_PREFIX}sim" cat /sys/class/net/eth0/statistics/tx_bytes)
graph_say "the simulator host sent $sim_tx_bytes bytes in $(( $(date +%s) - started )) s"
graph_stop recorder
tail -n 1 "$GRAPH_LOGS/recorder.log" | sed 's/^.*\]: /[multihost] /' >&2
graph_stop_all
graph_say "graph finished and test hosts removed after $(( $(date +%s) - started )) s"
fault_args=()
if [ "$FAULTS" = 1 ]; then fault_args=(--faults "$OUT/faults.tsv"); fi
"$PYTHON" "$ROOT/scripts/lib/multihost_audit.py" "$OUT/bag" --out "$OUT/multihost.json" \
  --captures "$OUT/rtps_root.json" "$OUT/rtps_switch.json" "${fault_args[@]}" >&2
"$ROOT/scripts/evaluate.sh" "$OUT/bag" --out "$OUT/report" --n 5 --workers 2
graph_say "done in $(( $(date +%s) - started )) s: $OUT/report/report.md, $OUT/multihost.json"
