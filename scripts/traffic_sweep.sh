#!/usr/bin/env bash
# The 20-scene traffic sweep of docs/planning.md ("Traffic scenes, swept"): scenes 1-20 of the
# traffic generator with its default parameters, holonomic and fixed-wing egos, nn, bb and gauss,
# seed 1. Writes docs/planning/traffic_sweep{,_fw}.{json,md}. Run on an otherwise idle machine
# (the plans run on iteration budgets; only the wall times depend on the machine).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning
mkdir -p "$out"
/usr/bin/time -f "traffic sweep: %e s wall" "$bin" sweep --traffic --scenes 1-20 \
  --methods nn,bb,gauss --seed 1 --json "$out/traffic_sweep.json" \
  --markdown "$out/traffic_sweep.md" > /dev/null
/usr/bin/time -f "traffic sweep fixed-wing: %e s wall" "$bin" sweep --traffic --fixed-wing \
  --scenes 1-20 --methods nn,bb,gauss --seed 1 --json "$out/traffic_sweep_fw.json" \
  --markdown "$out/traffic_sweep_fw.md" > /dev/null
