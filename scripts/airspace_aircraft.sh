#!/usr/bin/env bash
# Airspace scenes with moving aircraft (docs/scale.md, "Moving aircraft in the airspace"): writes
# scene 1 of the airspace generator with 300 aircraft at 5,000 and 20,000 standing obstacles to
# build/airspace/, plans each (nn and bb, one run each, 20 flights: the scene's own settings, with
# reachable culling and batched nn) and records its JSON, Markdown and picture in
# docs/planning/airspace_aircraft_N.*, the command's wall time and peak memory (GNU time -v) in
# docs/planning/airspace_aircraft_N.resources.json; plans the 5,000-obstacle scene again without
# culling (docs/planning/airspace_aircraft_5000_nocull.json) and under `mpirun -n 2`, and checks
# that the latter's JSON is the same (timing aside). Run alone on the machine, after
# scripts/build.sh (about 20 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
aircraft=300
mkdir -p build/airspace docs/planning
for n in 5000 20000; do
  scene=build/airspace/airspace_${n}_${aircraft}ac.yaml
  "$bin" scene --airspace --obstacles "$n" --airspace-aircraft "$aircraft" --number 1 --out "$scene"
  out=docs/planning/airspace_aircraft_$n
  /usr/bin/time -v "$bin" plan --scene "$scene" --seed 1 --methods nn,bb --json "$out.json" \
    --markdown "$out.md" --png "$out.png" >/dev/null 2>build/airspace/airspace_aircraft_$n.time
  python3 scripts/plan_resources.py build/airspace/airspace_aircraft_$n.time "$out.json" \
    "$out.resources.json" "obspace plan --scene airspace_${n}_${aircraft}ac.yaml --seed 1 --methods nn,bb" \
    "obstacles=$n" "aircraft=$aircraft"
  echo "airspace $n + $aircraft aircraft: $(grep -o '"wall_s": [0-9.]*' "$out.resources.json"), $(grep -o '"peak_rss_mib": [0-9.]*' "$out.resources.json")" >&2
done
# The same 5,000-obstacle scene without culling: what culling saves.
sed 's/^spaces: {cull: reachable, batch: true}$/spaces: {cull: none, batch: true}/' \
  build/airspace/airspace_5000_${aircraft}ac.yaml > build/airspace/airspace_5000_${aircraft}ac_nocull.yaml
grep -q '^spaces: {cull: none' build/airspace/airspace_5000_${aircraft}ac_nocull.yaml
"$bin" plan --scene build/airspace/airspace_5000_${aircraft}ac_nocull.yaml --seed 1 --methods nn,bb \
  --json docs/planning/airspace_aircraft_5000_nocull.json >/dev/null
export OMPI_ALLOW_RUN_AS_ROOT=${OMPI_ALLOW_RUN_AS_ROOT:-1} OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=${OMPI_ALLOW_RUN_AS_ROOT_CONFIRM:-1}
mpirun -n 2 "$bin" plan --scene build/airspace/airspace_5000_${aircraft}ac.yaml --seed 1 \
  --methods nn,bb --json build/airspace/airspace_aircraft_5000_mpi2.json >/dev/null
same=$(python3 scripts/same_outputs.py docs/planning/airspace_aircraft_5000.json build/airspace/airspace_aircraft_5000_mpi2.json)
echo "airspace 5000 + $aircraft aircraft under mpirun -n 2: $same" >&2
[[ $same == identical* ]]
