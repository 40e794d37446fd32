#!/usr/bin/env bash
# Closed loop against open loop (docs/planning.md, "Closed loop"): plans the bundled moving scenes
# and scenes 1-10 of the traffic generator (holonomic and fixed-wing) with nn, bb and gauss, each
# scene's own planner runs, 20 flights a plan open loop and 20 closed-loop flights from each
# method's first solved plan (`obspace plan --closed-loop`: the default sensor and replan
# settings), on one flight thread so that every replan's latency is one core's; records each scene's JSON and Markdown in
# docs/planning/closed_loop/ and the pooled comparison (scripts/closed_loop_summary.py) in
# docs/planning/closed_loop/summary.{json,md}, with the total wall time. Run alone on the machine
# after scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning/closed_loop
mkdir -p "$out" build/closed_loop
began=$(date +%s)
plan() {  # scene file, name
  "$bin" plan --scene "$1" --seed 1 --methods nn,bb,gauss --episodes 20 \
    --closed-loop --threads 1 --json "$out/$2.json" --markdown "$out/$2.md" >/dev/null
  echo "closed loop: $2 done ($(($(date +%s) - began)) s)" >&2
}
for s in motion_crossing motion_crossing_fw behavior_departures behavior_departures_fw; do
  plan "scenarios/scenes/$s.yaml" "$s"
done
for k in $(seq 1 10); do
  "$bin" scene --traffic --number "$k" --out "build/closed_loop/traffic_$k.yaml"
  plan "build/closed_loop/traffic_$k.yaml" "traffic_$k"
  "$bin" scene --traffic --fixed-wing --number "$k" --out "build/closed_loop/traffic_fw_$k.yaml"
  plan "build/closed_loop/traffic_fw_$k.yaml" "traffic_fw_$k"
done
python3 scripts/closed_loop_summary.py "$out" --wall-s $(($(date +%s) - began)) \
  --command "scripts/closed_loop.sh"
