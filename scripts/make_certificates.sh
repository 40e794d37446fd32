#!/usr/bin/env bash
# Writes the certificates the bundled scenes use (scenarios/certificates/, docs/certificates.md):
# the training-conditional rule, delta 0.05 at confidence 0.05, K = 100 fresh calibration
# instances per family, for the methods the scenes certify. About 1 min per certificate on the
# 2-core machine (behavior: the instances' GMM fits dominate).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=scenarios/certificates
mkdir -p "$out"
for family in sensor behavior; do
  for method in multi bb nn ilp; do
    echo "== $method $family" >&2
    "$bin" certify --method "$method:100" --family "$family" --alphas 0.8,0.9,0.95 --delta 0.05 \
      --confidence-delta 0.05 --calibration-instances 100 --truth 20000 --seed 1 \
      --out "$out/${method}_${family}.cert.json"
  done
done
