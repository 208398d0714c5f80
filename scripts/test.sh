#!/usr/bin/env bash
# Runs the whole test suite: sets up what is missing, then ruff and pytest.
# Extra arguments go to pytest (e.g. scripts/test.sh -k aitm). Exits non-zero on any failure,
# including "no tests collected". A failing test is rerun up to twice (pytest-rerunfailures:
# the integration tests time real processes on a shared machine); reruns are listed.
# The CPU-sensitive tests (marker cpu_kernels) then run a second time with other numpy /
# OpenBLAS kernels (scripts/other_kernels.py says which apply here, and why not the others).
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
kernels="$(python scripts/other_kernels.py)"
if [ -z "$kernels" ]; then
  echo "[test] pytest -m cpu_kernels with other kernels: skipped, no other kernel set applies here"
  exit 0
fi
echo "[test] pytest -m cpu_kernels with $kernels"
rc=0
# shellcheck disable=SC2086  # the assignments are words
env $kernels python -m pytest --reruns 2 -m cpu_kernels "$@" || rc=$?
if [ "$rc" -eq 5 ] && [ $# -gt 0 ]; then
  echo "[test] no cpu_kernels test among the selected ones"
  rc=0
fi
exit "$rc"
