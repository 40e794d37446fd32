#!/usr/bin/env bash
# The bundled scenes planned to a flight-level risk budget (docs/planning.md, "Risk budgets"):
# sensor_field (five static sensor obstacles) and motion_crossing (two aircraft), nn, bb and
# gauss with uniform and allocated levels, D = 0.05 and 0.02, seed 1, the scenes' own budgets,
# runs and flights, with the shipped track certificates. Writes
# docs/planning/risk_SCENE_D.{json,md}, then the summary (scripts/risk_tables.py).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning
T=scenarios/certificates/track
certs() {  # --track-certificate flags for the family's certificates in directory $1
  for m in nn bb gauss; do echo "--track-certificate $1/${m}_$2.track.json"; done
}
for D in 0.05 0.02; do
  # shellcheck disable=SC2046
  /usr/bin/time -f "risk sensor_field D=$D: %e s wall" "$bin" plan \
    --scene scenarios/scenes/sensor_field.yaml --methods nn,bb,gauss --risk "$D" \
    $(certs $T sensor) --json "$out/risk_sensor_field_$D.json" \
    --markdown "$out/risk_sensor_field_$D.md" > /dev/null
  # shellcheck disable=SC2046
  /usr/bin/time -f "risk motion_crossing D=$D: %e s wall" "$bin" plan \
    --scene scenarios/scenes/motion_crossing.yaml --methods nn,bb,gauss --risk "$D" \
    $(certs $T/motion_crossing motion) --json "$out/risk_motion_crossing_$D.json" \
    --markdown "$out/risk_motion_crossing_$D.md" > /dev/null
done
python3 scripts/risk_tables.py
