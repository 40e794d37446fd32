#!/usr/bin/env bash
# Plans the sensor and behavior scenes with multi-part spaces next to nn, bb and ilp, first as the
# methods come (alpha of the scene), then each scaled by its certificate
# (scenarios/certificates/, scripts/make_certificates.sh). Writes docs/planning/<scene>_multi.* and
# <scene>_certified.* (docs/planning.md quotes them).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning
for pair in sensor_field:sensor behavior_departures:behavior; do
  scene=${pair%%:*}
  family=${pair##*:}
  certs=()
  for m in nn bb ilp multi; do
    certs+=(--certificate "scenarios/certificates/${m}_${family}.cert.json")
  done
  for variant in multi certified; do
    extra=()
    [ "$variant" = certified ] && extra=("${certs[@]}")
    echo "== $scene $variant" >&2
    /usr/bin/time -f "$scene $variant: %e s wall" "$bin" plan --scene "scenarios/scenes/$scene.yaml" \
      --methods nn,bb,ilp,multi --seed 1 "${extra[@]}" --json "$out/${scene}_$variant.json" \
      --markdown "$out/${scene}_$variant.md" --png "$out/${scene}_$variant.png" > /dev/null
  done
done
