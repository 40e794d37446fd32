#!/usr/bin/env bash
# Runs every bundled scene with its own planner, repetitions and episodes and writes the JSON,
# Markdown, picture and OMPL log under docs/planning/ (docs/planning.md quotes them). Moving
# scenes also get a baseline of OMPL's RRT (first solution) for nn and bb: <scene>_rrt.*.
# Usage: scripts/planning_results.sh [SCENE.yaml ...]   (default: every bundled scene)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/planning
mkdir -p "$out"
scenes=("$@")
[[ ${#scenes[@]} -gt 0 ]] || scenes=(scenarios/scenes/*.yaml)
for scene in "${scenes[@]}"; do
  name=$(basename "$scene" .yaml)
  echo "== $name" >&2
  /usr/bin/time -f "$name: %e s wall" "$bin" plan --scene "$scene" --seed 1 \
    --json "$out/$name.json" --markdown "$out/$name.md" --png "$out/$name.png" \
    --ompl-log "$out/$name.log" > /dev/null
  if grep -q "time_offset" "$scene"; then  # a moving obstacle: space-time
    /usr/bin/time -f "$name RRT: %e s wall" "$bin" plan --scene "$scene" --seed 1 --planner RRT \
      --methods nn,bb --json "$out/${name}_rrt.json" --markdown "$out/${name}_rrt.md" > /dev/null
  fi
done
