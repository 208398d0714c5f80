#!/usr/bin/env bash
# Sets up everything pushlearn needs, idempotently:
#   1. checks python3.11, cmake and a C/C++ compiler (installs cmake/g++ with apt when root);
#   2. creates .venv and installs the pinned dependencies (requirements/*.txt) — the ROS 2
#      Jazzy wheels only when no system ROS 2 Jazzy is sourced;
#   3. installs the `ros2` command into the venv when no real ros2cli exists;
#   4. builds ros2_ws with colcon.
# A second run with nothing changed only compares two stamps and exits in about a second.
#
# Usage: scripts/setup.sh [--force]   (--force reinstalls and rebuilds)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
WS="$ROOT/ros2_ws"
FORCE=0
[ "${1:-}" = "--force" ] && FORCE=1

say() { echo "[setup] $*"; }
die() { echo "[setup] error: $*" >&2; exit 1; }

# ---------------------------------------------------------------- preconditions
missing_tools=()
command -v cmake >/dev/null 2>&1 || missing_tools+=(cmake)
command -v cc >/dev/null 2>&1 || command -v gcc >/dev/null 2>&1 || missing_tools+=(gcc)
command -v c++ >/dev/null 2>&1 || command -v g++ >/dev/null 2>&1 || missing_tools+=(g++)
if [ ${#missing_tools[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    say "installing ${missing_tools[*]} with apt-get"
    DEBIAN_FRONTEND=noninteractive apt-get update -qq >/dev/null \
      || die "apt-get update failed; install ${missing_tools[*]} by hand"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq cmake build-essential >/dev/null \
      || die "apt-get install failed; install ${missing_tools[*]} by hand"
  else
    die "missing ${missing_tools[*]}; run: sudo apt-get install -y cmake build-essential"
  fi
fi

# A sourced system ROS 2 Jazzy (e.g. /opt/ros/jazzy/setup.bash) is used instead of the wheels.
MODE=wheels
if [ "${ROS_DISTRO:-}" = "jazzy" ] && [ -z "${VIRTUAL_ENV:-}" ] \
   && python3 -c 'import rclpy' >/dev/null 2>&1; then
  MODE=system
fi
if [ -n "${VIRTUAL_ENV:-}" ] && [ "$VIRTUAL_ENV" != "$VENV" ]; then
  die "another virtual environment is active ($VIRTUAL_ENV); run 'deactivate' first"
fi

PYTHON=python3
if [ "$MODE" = wheels ]; then
  # The ROS 2 Jazzy wheels on PyPI are built for CPython 3.11 only.
  if command -v python3.11 >/dev/null 2>&1; then PYTHON=python3.11; fi
  "$PYTHON" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))' \
    || die "the ROS 2 Jazzy wheels need Python 3.11; found $("$PYTHON" --version 2>&1)"
fi
"$PYTHON" -c 'import venv, ensurepip' >/dev/null 2>&1 \
  || die "python venv/ensurepip missing; run: sudo apt-get install -y python3-venv"

# ---------------------------------------------------------------- virtual environment
if [ -f "$VENV/.pushlearn-mode" ] && [ "$(cat "$VENV/.pushlearn-mode")" != "$MODE" ]; then
  say "ROS source changed to '$MODE': recreating .venv"
  rm -rf "$VENV"
fi
if [ ! -x "$VENV/bin/python" ]; then
  say "creating .venv ($MODE ROS 2)"
  if [ "$MODE" = system ]; then
    "$PYTHON" -m venv --system-site-packages "$VENV"
  else
    "$PYTHON" -m venv "$VENV"
  fi
fi
[ -f "$VENV/.pushlearn-mode" ] || echo "$MODE" > "$VENV/.pushlearn-mode"

req_files=("$ROOT/requirements/python.txt" "$ROOT/requirements/test.txt")
[ "$MODE" = wheels ] && req_files+=("$ROOT/requirements/ros-jazzy-wheels.txt")
deps_hash="$(cat "${req_files[@]}" "$ROOT/scripts/setup.sh" | sha256sum | cut -c1-16)"
deps_stamp="$VENV/.pushlearn-deps-$deps_hash"
if [ $FORCE = 1 ] || [ ! -f "$deps_stamp" ]; then
  say "installing pinned dependencies (${req_files[*]##*/})"
  pip_args=(-q --disable-pip-version-check)
  for f in "${req_files[@]}"; do pip_args+=(-r "$f"); done
  "$VENV/bin/python" -m pip install "${pip_args[@]}" 2>&1 | grep -v "is ignored: it is neither" >&2 || true
  "$VENV/bin/python" -m pip check >/dev/null 2>&1 || true
  "$VENV/bin/python" -c 'import numpy, pybullet, mcap, yaml, pytest, rosbags, foxglove, cyclonedds, websockets' 2>/dev/null \
    || die "dependency install failed (see pip output above)"
  rm -f "$VENV"/.pushlearn-deps-*
  touch "$deps_stamp"
fi

# ---------------------------------------------------------------- ros2 command
# Only when there is no real ros2cli: then pushlearn_cli provides the subset we use.
ros2_wrapper="$VENV/bin/ros2"
if [ "$MODE" = wheels ] || ! command -v ros2 >/dev/null 2>&1; then
  cat > "$ros2_wrapper" <<'EOF'
#!/usr/bin/env bash
# pushlearn's ros2 command for installs without ros2cli (see scripts/setup.sh).
exec python3 -m pushlearn_cli "$@"
EOF
  chmod +x "$ros2_wrapper"
fi

# ---------------------------------------------------------------- colcon build
build_hash="$(cd "$ROOT" && { find src ros2_ws/cmake -type f ! -path '*/__pycache__/*' \
  -printf '%P %T@ %s\n' | sort; echo "$MODE"; } | sha256sum | cut -c1-16)"
build_stamp="$WS/install/.pushlearn-build-$build_hash"
if [ $FORCE = 1 ] || [ ! -f "$build_stamp" ]; then
  say "building ros2_ws"
  (
    set +u
    # shellcheck disable=SC1091
    source "$VENV/bin/activate"
    if [ "$MODE" = wheels ]; then
      export AMENT_PREFIX_PATH="$VENV${AMENT_PREFIX_PATH:+:$AMENT_PREFIX_PATH}"
      export CMAKE_PREFIX_PATH="$VENV${CMAKE_PREFIX_PATH:+:$CMAKE_PREFIX_PATH}"
    fi
    cd "$WS" && mkdir -p log
    colcon --log-base log build --base-paths src --event-handlers console_cohesion- \
      summary+ --cmake-args \
      "-DCMAKE_PROJECT_INCLUDE=$WS/cmake/drop_stale_wheel_includes.cmake" \
      "-DPython3_EXECUTABLE=$VENV/bin/python" -DBUILD_TESTING=OFF \
      > "$WS/log/last_setup_build.txt" 2>&1 \
      || { tail -n 40 "$WS/log/last_setup_build.txt" >&2; exit 1; }
  ) || die "colcon build failed (full log: ros2_ws/log/last_setup_build.txt)"
  rm -f "$WS"/install/.pushlearn-build-*
  touch "$build_stamp"
fi
say "ready ($MODE ROS 2). Next: source scripts/env.sh"
