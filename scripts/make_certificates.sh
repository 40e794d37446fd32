#!/usr/bin/env bash
# Writes the certificates the bundled scenes use (scenarios/certificates/, docs/certificates.md):
# the training-conditional rule (the default: delta 0.05, confidence delta 0.05), K = 100 fresh
# calibration instances, alphas 0.8/0.9/0.95, for the methods the scenes certify, each made for
# the generator a scene builds by default (its identity is in the file).
#   sensor (static): one scale per alpha, valid at every time;
#   behavior and motion (moving): one scale per alpha and lead time, for every slice of the
#   bundled scenes of the family (--lead-times-from); motion with 5,000 truth samples per lead
#   time (29 lead times of Box2D flights: 20,000 would take 45 minutes a certificate).
# Wall time on the project machine: recorded by scripts/regenerate_results.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=scenarios/certificates
mkdir -p "$out"
rm -f "$out"/*.cert.json
common=(--alphas 0.8,0.9,0.95 --delta 0.05 --calibration-instances 100 --seed 1)
for method in multi bb nn ilp; do
  echo "== $method sensor" >&2
  "$bin" certify --method "$method:100" --family sensor "${common[@]}" --truth 20000 \
    --out "$out/${method}_sensor.cert.json"
  echo "== $method behavior" >&2
  "$bin" certify --method "$method:100" --family behavior "${common[@]}" --truth 20000 \
    --lead-times-from scenarios/scenes/behavior_departures.yaml \
    --lead-times-from scenarios/scenes/behavior_departures_fw.yaml \
    --out "$out/${method}_behavior.cert.json"
done
for method in bb nn ilp; do
  echo "== $method motion" >&2
  "$bin" certify --method "$method:100" --family motion "${common[@]}" --truth 5000 \
    --lead-times-from scenarios/scenes/motion_crossing.yaml \
    --lead-times-from scenarios/scenes/motion_crossing_fw.yaml \
    --out "$out/${method}_motion.cert.json"
done
