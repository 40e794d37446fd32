#!/usr/bin/env bash
# Batched nn spaces against one set at a time (docs/scale.md, "Batched nn spaces"): plans airspace
# scene 1 at 5,000 and 20,000 obstacles (nn alone, the scene's one RRTConnect run and 20 flights)
# and the fixed-wing traffic scenes 1-3 (nn alone, their own 5 runs, 20 flights), once with
# `spaces: {batch: false}` added and once with `spaces: {batch: true}`; records each plan's JSON in
# docs/planning/batch/ (<scene>.json and <scene>_batch.json) and the comparison
# (scripts/cull_summary.py --variant batch) in docs/planning/batch/summary.{json,md}, with the
# total wall time. Run alone on the machine after scripts/build.sh: build times are compared.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning/batch
work=build/batch
mkdir -p "$out" "$work"
began=$(date +%s)
plan() {  # scene file, name
  { cat "$1"; printf '\nspaces: {batch: false}\n'; } >"$work/$2.yaml"
  { cat "$1"; printf '\nspaces: {batch: true}\n'; } >"$work/$2_batch.yaml"
  for variant in "$2" "$2_batch"; do
    "$bin" plan --scene "$work/$variant.yaml" --seed 1 --methods nn --episodes 20 \
      --json "$out/$variant.json" >/dev/null 2>"$work/$variant.log"
  done
  echo "batch: $2 done ($(($(date +%s) - began)) s)" >&2
}
for n in 5000 20000; do
  "$bin" scene --airspace --obstacles "$n" --number 1 --out "$work/airspace_$n.src.yaml"
  plan "$work/airspace_$n.src.yaml" "airspace_$n"
done
for k in 1 2 3; do
  "$bin" scene --traffic --fixed-wing --number "$k" --out "$work/traffic_fw_$k.src.yaml"
  plan "$work/traffic_fw_$k.src.yaml" "traffic_fw_$k"
done
python3 scripts/cull_summary.py "$out" --variant batch --wall-s $(($(date +%s) - began)) \
  --command "scripts/batch_spaces.sh"
