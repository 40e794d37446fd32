#!/usr/bin/env bash
# Plans bundled scenes with multi-part spaces next to nn, bb and ilp, first as the methods come
# (the scene's alpha: <scene>_multi.*), then each scaled by its certificate (<scene>_certified.*;
# scenarios/certificates/, scripts/make_certificates.sh; the moving scenes' certificates cover
# every slice's lead time). docs/planning.md quotes them.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning
run() {  # run SCENE VARIANT METHODS [--certificate FILE ...]
  local scene=$1 variant=$2 methods=$3
  shift 3
  echo "== $scene $variant" >&2
  /usr/bin/time -f "$scene $variant: %e s wall" "$bin" plan --scene "scenarios/scenes/$scene.yaml" \
    --methods "$methods" --seed 1 "$@" --json "$out/${scene}_$variant.json" \
    --markdown "$out/${scene}_$variant.md" --png "$out/${scene}_$variant.png" > /dev/null
}
certificates() {  # certificates FAMILY METHOD...
  local family=$1
  shift
  for m in "$@"; do
    printf -- '--certificate\nscenarios/certificates/%s_%s.cert.json\n' "$m" "$family"
  done
}
for pair in sensor_field:sensor behavior_departures:behavior; do
  scene=${pair%%:*}
  family=${pair##*:}
  run "$scene" multi nn,bb,ilp,multi
  mapfile -t certs < <(certificates "$family" nn bb ilp multi)
  run "$scene" certified nn,bb,ilp,multi "${certs[@]}"
done
mapfile -t certs < <(certificates motion nn bb ilp)
run motion_crossing certified nn,bb,ilp "${certs[@]}"
