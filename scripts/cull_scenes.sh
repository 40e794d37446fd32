#!/usr/bin/env bash
# Culling by the reachable region against no culling (docs/scale.md, "Culling by the reachable
# region"): plans the bundled moving scenes (5 runs a method) and scenes 1-10 of the fixed-wing
# traffic generator (their own 5 runs) with nn and bb, 20 flights a plan, once with `spaces: {cull:
# none}` added and once with `spaces: {cull: reachable}`; records each plan's JSON in docs/planning/cull/
# (<scene>.json and <scene>_cull.json) and the comparison (scripts/cull_summary.py) in
# docs/planning/cull/summary.{json,md}, with the total wall time. Run alone on the machine after
# scripts/build.sh: the spaces' build times are compared.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning/cull
work=build/cull
mkdir -p "$out" "$work"
began=$(date +%s)
plan() {  # scene file, name, extra options
  local scene=$1 name=$2
  shift 2
  { cat "$scene"; printf '\nspaces: {cull: none}\n'; } >"$work/$name.yaml"
  { cat "$scene"; printf '\nspaces: {cull: reachable}\n'; } >"$work/${name}_cull.yaml"
  for variant in "$name" "${name}_cull"; do
    "$bin" plan --scene "$work/$variant.yaml" --seed 1 --methods nn,bb --episodes 20 "$@" \
      --json "$out/$variant.json" >/dev/null 2>"$work/$variant.log"
  done
  echo "cull: $name done ($(($(date +%s) - began)) s)" >&2
}
for s in motion_crossing motion_crossing_fw behavior_departures behavior_departures_fw; do
  plan "scenarios/scenes/$s.yaml" "$s" --repetitions 5
done
for k in $(seq 1 10); do
  "$bin" scene --traffic --fixed-wing --number "$k" --out "$work/traffic_fw_$k.src.yaml"
  plan "$work/traffic_fw_$k.src.yaml" "traffic_fw_$k"
done
python3 scripts/cull_summary.py "$out" --wall-s $(($(date +%s) - began)) \
  --command "scripts/cull_scenes.sh"
