#!/usr/bin/env bash
# Airspace scenes (docs/scale.md, "Airspace scenes"): writes scene 1 of the airspace generator at
# 5,000 and 20,000 obstacles to build/airspace/, plans each (nn and bb, one RRTConnect run each,
# 20 flights: the scene's own settings) and records its JSON, Markdown and picture in
# docs/planning/airspace_N.*, and the command's wall time and peak memory (GNU time -v) in
# docs/planning/airspace_N.resources.json; then plans the 5,000-obstacle scene again under
# `mpirun -n 2` and checks that its JSON is the same (timing aside). Run alone on the machine,
# after scripts/build.sh (about 5 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
mkdir -p build/airspace docs/planning
for n in 5000 20000; do
  scene=build/airspace/airspace_$n.yaml
  "$bin" scene --airspace --obstacles "$n" --number 1 --out "$scene"
  out=docs/planning/airspace_$n
  /usr/bin/time -v "$bin" plan --scene "$scene" --seed 1 --methods nn,bb --json "$out.json" \
    --markdown "$out.md" --png "$out.png" >/dev/null 2>build/airspace/airspace_$n.time
  python3 scripts/plan_resources.py build/airspace/airspace_$n.time "$out.json" "$out.resources.json" \
    "obspace plan --scene airspace_$n.yaml --seed 1 --methods nn,bb" "obstacles=$n"
  echo "airspace $n: $(grep -o '"wall_s": [0-9.]*' "$out.resources.json"), $(grep -o '"peak_rss_mib": [0-9.]*' "$out.resources.json")" >&2
done
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1} OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
mpirun -n 2 "$bin" plan --scene build/airspace/airspace_5000.yaml --seed 1 --methods nn,bb \
  --json build/airspace/airspace_5000_mpi2.json >/dev/null
same=$(python3 scripts/same_outputs.py docs/planning/airspace_5000.json build/airspace/airspace_5000_mpi2.json)
echo "airspace 5000 under mpirun -n 2: $same" >&2
[[ $same == identical* ]]
