#!/usr/bin/env bash
# The 20-scene traffic sweep of docs/planning.md ("Traffic scenes, swept"): scenes 1-20 of the
# traffic generator with its default parameters, nn, bb and gauss, seed 1.
# Usage: scripts/traffic_sweep.sh               holonomic ego: docs/planning/traffic_sweep.{json,md}
#        scripts/traffic_sweep.sh --fixed-wing  fixed-wing ego: docs/planning/traffic_sweep_fw.*
# Run on an otherwise idle machine (the plans run on iteration budgets; only the wall times
# depend on the machine).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning
mkdir -p "$out"
name=traffic_sweep
flags=()
if [[ ${1:-} == --fixed-wing ]]; then
  name=traffic_sweep_fw
  flags=(--fixed-wing)
elif [[ $# -gt 0 ]]; then
  echo "traffic_sweep.sh: unknown argument '$1' (--fixed-wing)" >&2
  exit 2
fi
/usr/bin/time -f "$name: %e s wall" "$bin" sweep --traffic "${flags[@]}" --scenes 1-20 \
  --methods nn,bb,gauss --seed 1 --json "$out/$name.json" --markdown "$out/$name.md" > /dev/null
