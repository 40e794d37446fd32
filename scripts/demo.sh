#!/usr/bin/env bash
# The README's main command: builds if needed, then runs the default scene end to end (obstacle
# spaces from every method, OMPL plans, Box2D flights) and writes its table, JSON, picture and OMPL
# benchmark log to an output folder (default: demo-output/, or the first argument).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-demo-output}
mkdir -p "$out"
scripts/build.sh >/dev/null
build/bin/obspace plan --scene scenarios/scenes/sensor_field.yaml \
  --json "$out/sensor_field.json" --markdown "$out/sensor_field.md" \
  --png "$out/sensor_field.png" --ompl-log "$out/sensor_field.log"
echo "obspace: wrote $out/sensor_field.{md,json,png,log}" >&2
