# Source this file (bash): `source scripts/env.sh`. Run scripts/setup.sh first.
# Activates .venv, makes the ROS 2 Jazzy install (wheels or system) and ros2_ws visible,
# and keeps DDS on loopback unless you chose otherwise.
_pl_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
_pl_opts="$-"
set +u
if [ ! -x "$_pl_root/.venv/bin/python" ] || [ ! -f "$_pl_root/ros2_ws/install/setup.bash" ]; then
  echo "[env] pushlearn is not set up yet; run: $_pl_root/scripts/setup.sh" >&2
else
  # shellcheck disable=SC1091
  source "$_pl_root/.venv/bin/activate"
  if [ "$(cat "$_pl_root/.venv/.pushlearn-mode" 2>/dev/null)" = wheels ]; then
    case ":${AMENT_PREFIX_PATH:-}:" in
      *":$VIRTUAL_ENV:"*) ;;
      *) export AMENT_PREFIX_PATH="$VIRTUAL_ENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}" ;;
    esac
  fi
  # shellcheck disable=SC1091
  source "$_pl_root/ros2_ws/install/setup.bash"
  export RMW_IMPLEMENTATION="${RMW_IMPLEMENTATION:-rmw_fastrtps_cpp}"
  export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
  export PUSHLEARN_ROOT="$_pl_root"
fi
case "$_pl_opts" in *u*) set -u ;; esac
unset _pl_root _pl_opts
