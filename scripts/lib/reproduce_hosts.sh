# reproduce.sh --hosts N: its graphs on N simulator+model host pairs (source it after graph.sh;
# bash; root). The hosts are network namespaces (scripts/lib/netns.sh) named pl<PID>-*, PID
# the reproduce.sh that made them, so that runs beside each other and beside multihost.sh
# never share or remove each other's hosts: switch pl<PID>-switch, and for pair I
# pl<PID>-simI (198.18.0.<2I-1>/24: sim_node and the recorder) and pl<PID>-modelI
# (198.18.0.<2I>/24: model_node and the runner), all on the switch's bridge. Each pair is one
# of reproduce.sh's graphs (graph_a on pair 1, graph_b on pair 2, graph_c on pair 3, ...) on
# its own ROS_DOMAIN_ID; DDS discovers over the test network only
# (ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET, UDPv4, as in multihost.sh). The evaluation stays in
# the root namespace (it reads bags, no DDS).
#   reproduce_hosts_up N     check root and iproute2, remove the hosts of earlier runs whose
#                            script is gone (killed before its teardown), make the hosts,
#                            and set GRAPH_AFTER_STOP to remove them when the script ends
#   reproduce_hosts_place TAG   GRAPH_HOSTS for the graph TAG (graph_a, graph_b, ...): its
#                            sim and recorder on its pair's sim host, model and runner on the
#                            model host
#   reproduce_hosts_down     stop what runs on this run's hosts and remove them (only in the
#                            shell that made them: the graphs' subshells stop their own nodes)
# SIM_HOST_ARGS holds the simulator's extra parameters across hosts: command_timeout 0, as in
# multihost.sh (the default 1 s timeout would step the idle world while discovery across the
# hosts is still going on, and the results would no longer be those of the single-host run).

# shellcheck disable=SC1091
source "$(dirname "${BASH_SOURCE[0]}")/netns.sh"
SIM_HOST_ARGS=(-p command_timeout:=0.0)

reproduce_hosts_up() {
  local pairs="$1" i
  if [ "$(id -u)" -ne 0 ]; then
    echo "reproduce.sh: --hosts needs root to create network namespaces (run it with sudo)" >&2
    exit 1
  fi
  command -v ip > /dev/null || { echo "reproduce.sh: 'ip' (iproute2) not found" >&2; exit 1; }
  REPRODUCE_HOSTS_OWNER=$BASHPID
  netns_for_this_run
  GRAPH_AFTER_STOP=reproduce_hosts_down
  graph_install_traps
  netns_switch
  for ((i = 1; i <= pairs; i++)); do
    netns_host "sim$i" "198.18.0.$((2 * i - 1))"
    netns_host "model$i" "198.18.0.$((2 * i))"
  done
  export ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET FASTDDS_BUILTIN_TRANSPORTS=UDPv4
  graph_say "$pairs host pairs ${NETNS_PREFIX}sim1/model1 .. sim$pairs/model$pairs on 198.18.0.0/24"
}

reproduce_hosts_place() {
  local letter="${1#graph_}" pair
  pair=$(( $(printf '%d' "'$letter") - 96 ))
  GRAPH_HOSTS=([sim]="${NETNS_PREFIX}sim$pair" [recorder]="${NETNS_PREFIX}sim$pair"
               [model]="${NETNS_PREFIX}model$pair" [runner]="${NETNS_PREFIX}model$pair")
}

reproduce_hosts_down() {
  [ "$BASHPID" = "${REPRODUCE_HOSTS_OWNER:-}" ] || return 0
  netns_remove_saying
}
