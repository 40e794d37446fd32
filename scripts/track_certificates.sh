#!/usr/bin/env bash
# Writes the track certificates the risk budgets use (scenarios/certificates/track/,
# docs/planning.md "Risk budgets"): nn, bb and gauss at base alpha 0.9 with 100 visible samples,
# K = 999 fresh calibration instances (levels up to 0.999), seed 1, for the traffic generator's
# schedule (slices every 5 s to 140 s; aircraft at time offset 3 s, departures at 0-10 s), and
# in track/motion_crossing/ motion for the bundled motion_crossing scene (slices every 2.5 s to
# 70 s, time offset 3 s).
#   scripts/track_certificates.sh            the shipped certificates
#   scripts/track_certificates.sh --fresh D  the same runs under seed 2 into D (fresh instances:
#                                            scripts/track_coverage.py measures the coverage)
# Wall time on the project machine: motion 95 s, sensor 2 s, behavior 9.4 min,
# motion_crossing's motion about 50 s.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=scenarios/certificates/track
seed=1
K=999
if [[ ${1:-} == --fresh ]]; then
  out=${2:?--fresh needs a directory}
  seed=2
  K=${3:-999}
fi
mkdir -p "$out"
methods=(--methods nn,bb,gauss --samples 100 --base-alpha 0.9 --calibration-instances "$K"
         --seed "$seed")
common=("${methods[@]}" --out-dir "$out")
"$bin" certify-track --family motion --slice 5 --horizon 140 --offsets 3:3 "${common[@]}"
"$bin" certify-track --family sensor "${common[@]}"
"$bin" certify-track --family behavior --slice 5 --horizon 140 --offsets 0:10 "${common[@]}"
"$bin" certify-track --family motion --slice 2.5 --horizon 70 --offsets 3:3 \
  "${methods[@]}" --out-dir "$out/motion_crossing"
