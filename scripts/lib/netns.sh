# Test hosts made of Linux network namespaces for pushlearn's multi-host scripts (source it
# after graph.sh; bash; root). A run names its namespaces pl<PID>-* (PID: the script's), so
# that runs beside each other (another worktree's tests, a reproduce.sh --hosts beside a
# multihost.sh) never share, clean up or tear down each other's hosts; every link lives inside
# the namespaces (veth pairs created there, never in the root namespace); addresses come from
# 198.18.0.0/24, the benchmarking range, and are assigned inside the namespaces only (each run
# has its own switch, so runs may use the same addresses).
#   netns_for_this_run       remove the hosts of earlier runs whose script is gone
#                            (netns_remove_stale), then name this run's pl$$-*
#   netns_remove_stale       for every pl<PID>-* whose PID is no live multihost.sh or
#                            reproduce.sh (killed before its teardown): stop its processes and
#                            delete its namespaces, saying so
#   netns_remove_leftovers   stop the processes of this run's namespaces and delete them; also
#                            links of that name in the root namespace, of which a correct run
#                            makes none
#   netns_remove_saying      netns_remove_leftovers, saying (graph_say) how many processes it
#                            stopped and which namespaces could not be removed: a script's teardown
#   netns_switch             the switch: namespace <prefix>switch with bridge br0
#   netns_host NAME ADDR     namespace <prefix>NAME, its eth0 (ADDR/24) patched into br0 through a
#                            veth pair whose switch end is called NAME; loopback up; a route for
#                            multicast (DDS discovery) on eth0
#   netns_cable NAME up|down pull or plug the host's cable: the switch end goes down, so the
#                            host's eth0 loses its carrier but keeps its address and routes
#   netns_limit NAME RATE    token bucket filter (tc tbf) on the host's egress; netns_unlimit NAME
#   netns_names, netns_pids  this run's namespaces, the pids of the processes inside them
#   netns_teardown           delete this run's namespaces (their veth pairs go with them)
#   netns_use_prefix PREFIX  act on the namespaces PREFIX* (netns_for_this_run sets pl$$-)

NETNS_SUBNET_BITS=24

netns_use_prefix() {
  NETNS_PREFIX="$1"
  NETNS_SWITCH="${NETNS_PREFIX}switch"
}
NETNS_RUN_PATTERN='^pl[0-9]+-'

netns_remove_stale() {
  local prefix pid
  for prefix in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -oE "$NETNS_RUN_PATTERN" \
                  | sort -u); do
    pid="${prefix//[^0-9]/}"
    if tr '\0' ' ' < "/proc/$pid/cmdline" 2>/dev/null | grep -qE "multihost.sh|reproduce.sh"; then
      continue
    fi
    netns_use_prefix "$prefix"
    graph_say "removing the test hosts of an earlier run: $(netns_names | xargs)"
    netns_remove_leftovers
  done
}

netns_for_this_run() {
  netns_remove_stale
  netns_use_prefix "pl$$-"
}

netns_names() { ip netns list 2>/dev/null | awk '{print $1}' | grep "^${NETNS_PREFIX}" || true; }

netns_pids() {
  local ns
  for ns in $(netns_names); do ip netns pids "$ns" 2>/dev/null || true; done
}

netns_teardown() {
  local ns link
  for ns in $(netns_names); do ip netns del "$ns" 2>/dev/null || true; done
  for link in $(ip -o link show 2>/dev/null | awk -F': ' '{print $2}' | cut -d@ -f1 \
                | grep "^${NETNS_PREFIX}" || true); do
    ip link del "$link" 2>/dev/null || true
  done
}

netns_remove_leftovers() {
  local pid pids
  pids=$(netns_pids)
  for pid in $pids; do kill -TERM "$pid" 2>/dev/null || true; done
  for pid in $pids; do  # 5 s for a clean exit, then SIGKILL
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$pid" 2>/dev/null || true
  done
  netns_teardown
}

netns_remove_saying() {
  local left
  left=$(netns_pids | wc -w)
  if [ "$left" -gt 0 ]; then graph_say "stopping $left processes left on the test hosts"; fi
  netns_remove_leftovers
  if [ -n "$(netns_names)" ]; then graph_say "error: namespaces left: $(netns_names | xargs)"; fi
}

netns_switch() {
  ip netns add "$NETNS_SWITCH"
  ip -n "$NETNS_SWITCH" link set lo up
  ip -n "$NETNS_SWITCH" link add br0 type bridge mcast_snooping 0
  ip -n "$NETNS_SWITCH" link set br0 up
}

netns_host() {
  local name="$1" addr="$2" ns="${NETNS_PREFIX}$1"
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  ip -n "$ns" link add eth0 type veth peer name "$name" netns "$NETNS_SWITCH"
  ip -n "$NETNS_SWITCH" link set "$name" master br0
  ip -n "$NETNS_SWITCH" link set "$name" up
  ip -n "$ns" addr add "$addr/$NETNS_SUBNET_BITS" dev eth0
  ip -n "$ns" link set eth0 up
  ip -n "$ns" route add 224.0.0.0/4 dev eth0
}

netns_cable() { ip -n "$NETNS_SWITCH" link set "$1" "$2"; }

netns_limit() {
  # latency 50 ms: packets that would wait longer in the bucket's queue are dropped, so the
  # limit loses packets as an overloaded link does, not only delays them.
  tc -n "${NETNS_PREFIX}$1" qdisc add dev eth0 root tbf rate "$2" burst 4kb latency 50ms
}

netns_unlimit() { tc -n "${NETNS_PREFIX}$1" qdisc del dev eth0 root; }
