#!/usr/bin/env bash
# Runs the whole test suite: sets up what is missing, then ruff and pytest.
# Extra arguments go to pytest (e.g. scripts/test.sh -k aitm). Exits non-zero on any failure,
# including "no tests collected". A failing test is rerun up to twice (pytest-rerunfailures:
# the integration tests time real processes on a shared machine); reruns are listed.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$ROOT/scripts/setup.sh"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
export ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
cd "$ROOT"
echo "[test] ruff"
ruff check src tests scripts
echo "[test] pytest"
python -m pytest --reruns 2 "$@"
