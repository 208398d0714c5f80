#!/usr/bin/env bash
# Offline evaluation of recorded experiments: scripts/evaluate.sh BAG... --out DIR [options]
# Replays the bags into fresh core models (no ROS graph needed) and writes DIR/results.json,
# DIR/report.md and PNG figures. `scripts/evaluate.sh --help` lists the options, e.g.
# `--simulate fixed_training,move_to_target` to produce the runs from the physics core.
set -eo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$ROOT/scripts/env.sh"
IFS=':' read -r -a prefixes <<< "${AMENT_PREFIX_PATH:-}"
for prefix in "${prefixes[@]}"; do
  exe="$prefix/lib/pushlearn_models/evaluate"
  if [ -n "$prefix" ] && [ -x "$exe" ]; then
    exec "$exe" "$@"
  fi
done
echo "evaluate.sh: pushlearn_models/evaluate is not installed; run $ROOT/scripts/setup.sh" >&2
exit 1
