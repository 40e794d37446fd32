#!/usr/bin/env bash
# Runs every bundled scene with its own repetitions and episodes and writes the JSON, Markdown,
# picture and OMPL log under docs/planning/ (docs/planning.md quotes them).
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/planning
mkdir -p "$out"
for scene in scenarios/scenes/*.yaml; do
  name=$(basename "$scene" .yaml)
  echo "== $name" >&2
  /usr/bin/time -f "$name: %e s wall" build/bin/obspace plan --scene "$scene" --seed 1 \
    --json "$out/$name.json" --markdown "$out/$name.md" --png "$out/$name.png" \
    --ompl-log "$out/$name.log" > /dev/null
done
