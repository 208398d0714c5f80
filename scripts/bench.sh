#!/usr/bin/env bash
# Every pushlearn benchmark in one command: prints one table (what, ours, the reference
# measured in the same run, ratio, target, met?) and writes DIR/results.json, with each
# piece's JSON and log beside it. See scripts/bench/bench_report.py for the pieces.
#
# Usage: scripts/bench.sh [--out DIR] [--full] [--quick] [--only sim,model_cost,aitm,recorder,graph]
#   --out DIR   output directory (default: out/bench, git-ignored)
#   --full      also time scripts/reproduce.sh (minutes; --reproduce-limit S stops it after
#               S seconds, default 1800, and reports it unfinished)
#   --quick     short settings to check the tooling; not for reported figures
#   --only      run only these pieces
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
OUT="$ROOT/out/bench"
ARGS=()
while [ $# -gt 0 ]; do
  case "$1" in
    --out) [ $# -ge 2 ] || { echo "bench.sh: --out needs a directory" >&2; exit 2; }
           OUT="$2"; shift 2 ;;
    --full|--quick) ARGS+=("$1"); shift ;;
    --only|--reproduce-limit)
            [ $# -ge 2 ] || { echo "bench.sh: $1 needs a value" >&2; exit 2; }
            ARGS+=("$1" "$2"); shift 2 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "bench.sh: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done
"$ROOT/scripts/setup.sh" >&2
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
exec python "$ROOT/scripts/bench/bench_report.py" --out "$OUT" "${ARGS[@]}"
