#!/usr/bin/env bash
# The risk-budget sweeps of docs/planning.md ("Risk budgets"): scenes 1-20 of the traffic
# generator (holonomic ego, its default parameters), nn, bb and gauss, each with uniform and
# allocated levels, at flight-level budgets D = 0.05 and 0.02, seed 1, 100 flights per plan (the
# generator's 20 cannot show a bound of 0.02), with the shipped track
# certificates (scenarios/certificates/track/). Writes docs/planning/traffic_sweep_risk_D.{json,md}
# and then the summary table and picture (scripts/risk_tables.py).
# Run on an otherwise idle machine (iteration budgets: only the wall times depend on it).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning
for D in 0.05 0.02; do
  /usr/bin/time -f "risk sweep D=$D: %e s wall" "$bin" sweep --traffic --scenes 1-20 \
    --methods nn,bb,gauss --seed 1 --risk "$D" --traffic-episodes 100 \
    --track-certificates scenarios/certificates/track \
    --json "$out/traffic_sweep_risk_$D.json" --markdown "$out/traffic_sweep_risk_$D.md" > /dev/null
done
python3 scripts/risk_tables.py
