# Shared process helpers for pushlearn's experiment scripts (source it; bash).
#   graph_domain            choose a free private ROS_DOMAIN_ID (held until the script exits;
#                           GRAPH_DOMAIN_ID: one that a parent script holds)
#   graph_start NAME CMD..  start CMD in its own process group, output in $GRAPH_LOGS/NAME.log;
#                           inside network namespace ${GRAPH_HOSTS[NAME]} where that is set
#   graph_wait_log NAME TEXT [SECONDS]   wait until NAME's log contains TEXT
#   graph_wait_recording NAME [SECONDS]   wait until recorder NAME has subscribed to the
#                           lock-step topics (world_state, actuator_command, prediction)
#   graph_stop NAME         SIGTERM NAME's process group, SIGKILL after $GRAPH_STOP_TIMEOUT s
#   graph_stop_all          stop everything started, newest first (installed as an EXIT
#                           trap), then run $GRAPH_AFTER_STOP if set (a command: the
#                           script's own teardown); an INT or TERM meanwhile is acted on once
#                           all stopped
#   graph_hold_signals      note INT and TERM instead of acting on them (first in a trap)
#   graph_executable PKG EXE   path of PKG's installed EXE (what `ros2 run PKG EXE` runs)
# Every process is started with setsid, so stopping a group also stops its children and
# nothing outlives the script, also on Ctrl-C or SIGTERM. Background processes of a
# non-interactive shell ignore SIGINT, so they are stopped with SIGTERM, which rclpy nodes and
# the recorder handle like Ctrl-C (clean shutdown, bag closed).

# Recorder in the loop (pushlearn_sim/recorder_gate.py), on in every script that records
# evaluation bags: the lock-step simulator steps past a frame only once the recorder has
# written it, so that a loaded machine slows the graph down instead of losing messages.
GRAPH_SIM_WAITS_FOR_RECORDER=(-p wait_for_recorder:=true)
GRAPH_RECORDER_IN_LOOP=(--ros-args -p progress:=true)

GRAPH_LOGS="${GRAPH_LOGS:-${TMPDIR:-/tmp}/pushlearn-graph-$$}"
GRAPH_STOP_TIMEOUT="${GRAPH_STOP_TIMEOUT:-10}"
GRAPH_NAMES=()
declare -A GRAPH_PIDS=()
declare -A GRAPH_HOSTS=()  # NAME -> network namespace (scripts/lib/reproduce_hosts.sh)

graph_say() { echo "[${GRAPH_TAG:-graph}] $*" >&2; }

graph_domain() {
  # A domain id in 150..229 that no other pushlearn script holds (flock on a lock file), or
  # GRAPH_DOMAIN_ID: the one a parent script holds and shares (scripts/view.sh).
  local dir="${TMPDIR:-/tmp}/pushlearn-script-domains" id fd
  if [ -n "${GRAPH_DOMAIN_ID:-}" ]; then
    export ROS_DOMAIN_ID="$GRAPH_DOMAIN_ID"
    export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
    return 0
  fi
  mkdir -p "$dir"
  for id in $(seq 150 229); do
    exec {fd}>"$dir/$id.lock"
    if flock -n "$fd"; then
      export ROS_DOMAIN_ID="$id"
      export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
      return 0
    fi
    exec {fd}>&-
  done
  graph_say "error: no free ROS_DOMAIN_ID in 150..229"
  return 1
}

graph_start() {
  local name="$1"; shift
  mkdir -p "$GRAPH_LOGS"
  if [ -n "${GRAPH_HOSTS[$name]:-}" ]; then set -- ip netns exec "${GRAPH_HOSTS[$name]}" "$@"; fi
  # Its own session (a Ctrl-C reaches it once, from here); PUSHLEARN_STOP_WITH_PID makes a
  # pushlearn node stop by itself should this script be SIGKILLed (pushlearn_common.starter_watch).
  PUSHLEARN_STOP_WITH_PID=$$ setsid "$@" > "$GRAPH_LOGS/$name.log" 2>&1 < /dev/null &
  GRAPH_PIDS[$name]=$!
  GRAPH_NAMES+=("$name")
}

graph_executable() {
  # Looked up once, so that a script starting many nodes does not pay for the `ros2 run`
  # front end (a Python start-up) every time.
  local package="$1" name="$2" prefix prefixes
  IFS=':' read -r -a prefixes <<< "${AMENT_PREFIX_PATH:-}"
  for prefix in "${prefixes[@]}"; do
    if [ -n "$prefix" ] && [ -x "$prefix/lib/$package/$name" ]; then
      echo "$prefix/lib/$package/$name"
      return 0
    fi
  done
  graph_say "error: $package/$name is not installed (AMENT_PREFIX_PATH); run scripts/setup.sh"
  return 1
}

graph_alive() { kill -0 "${GRAPH_PIDS[$1]}" 2>/dev/null; }

graph_wait_log() {
  local name="$1" text="$2" seconds="${3:-30}" i
  for ((i = 0; i < seconds * 20; i++)); do
    grep -qF -- "$text" "$GRAPH_LOGS/$name.log" 2>/dev/null && return 0
    graph_alive "$name" || break
    sleep 0.05
  done
  graph_say "error: $name did not report '$text' (log: $GRAPH_LOGS/$name.log)"
  tail -n 20 "$GRAPH_LOGS/$name.log" >&2 2>/dev/null || true
  return 1
}

graph_wait_recording() {
  # "Recording to" is not enough: a recorder that records everything (-a) subscribes to a
  # topic once it has discovered it, and the simulator steps without its recorder until it
  # has discovered the recorder's progress (recorder_gate.py). Across network namespaces
  # under load that took 3 s after "Recording to", and a runner started meanwhile had its
  # first 2 runs stepped and lost to the bag.
  local name="$1" seconds="${2:-60}" topic
  for topic in world_state actuator_command prediction; do
    graph_wait_log "$name" "Subscribed to topic '/$topic'" "$seconds" || return 1
  done
}

graph_wait() {
  # Wait for NAME to exit and return its exit status.
  local name="$1" status=0
  wait "${GRAPH_PIDS[$name]}" || status=$?
  unset "GRAPH_PIDS[$name]"
  return "$status"
}

graph_stop() {
  local name="$1" pid i
  pid="${GRAPH_PIDS[$name]:-}"
  [ -n "$pid" ] || return 0
  kill -TERM -- "-$pid" 2>/dev/null || true
  for ((i = 0; i < GRAPH_STOP_TIMEOUT * 20; i++)); do
    kill -0 -- "-$pid" 2>/dev/null || break
    sleep 0.05
  done
  if kill -0 -- "-$pid" 2>/dev/null; then
    graph_say "$name did not stop within ${GRAPH_STOP_TIMEOUT} s: killing it"
    kill -KILL -- "-$pid" 2>/dev/null || true
  fi
  wait "$pid" 2>/dev/null || true
  unset "GRAPH_PIDS[$name]"
}

graph_hold_signals() {
  # From now on an INT or TERM is only noted (GRAPH_HELD_SIGNAL), not acted on: stopping must
  # not be cut short (Ctrl-C followed by a parent script's TERM would otherwise leave the
  # rest running). Called first thing in every trap, so that no other command leaves a window.
  trap 'GRAPH_HELD_SIGNAL=130' INT
  trap 'GRAPH_HELD_SIGNAL=143' TERM
}

graph_stop_all() {
  # Stops with signals held back, then acts on one that arrived meanwhile.
  graph_hold_signals
  local i
  for ((i = ${#GRAPH_NAMES[@]} - 1; i >= 0; i--)); do
    graph_stop "${GRAPH_NAMES[$i]}"
  done
  GRAPH_NAMES=()
  if [ -n "${GRAPH_AFTER_STOP:-}" ]; then "$GRAPH_AFTER_STOP"; fi
  graph_signal_traps
  if [ -n "${GRAPH_HELD_SIGNAL:-}" ]; then exit "$GRAPH_HELD_SIGNAL"; fi
}

graph_signal_traps() {  # INT and TERM end the script; its EXIT trap stops what it started
  trap 'graph_hold_signals; graph_say "interrupted: stopping the graph"; exit 130' INT
  trap 'graph_hold_signals; graph_say "terminated: stopping the graph"; exit 143' TERM
}

graph_install_traps() {
  trap 'graph_stop_all' EXIT
  graph_signal_traps
}
