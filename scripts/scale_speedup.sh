#!/usr/bin/env bash
# Wall time of evaluate, dataset, plan and train as one process and as 2 MPI ranks (one thread
# each, so both use the same cores), and one process with 2 threads for comparison; the outputs
# of 1 and 2 ranks are compared (timing fields aside). docs/scale.md records its output. Run
# alone on the machine, after scripts/build.sh.
# Usage: scripts/scale_speedup.sh [OUT_DIR]    (about 8 minutes; prints a Markdown table)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-$(mktemp -d)}
mkdir -p "$out"
bin=$PWD/build/bin/obspace
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1  # the container runs as root
seconds() { # seconds DIR CMD...: runs CMD in DIR, prints its wall time
  local dir=$1
  shift
  mkdir -p "$dir"
  local t0 t1
  t0=$(date +%s.%N)
  (cd "$dir" && "$@" >out.txt 2>err.txt) || { tail -5 "$dir/err.txt" >&2; exit 1; }
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc
}
row() { # row NAME OUTPUT THREADS_OPTION ARGS...: one table row
  local name=$1 output=$2 threads=$3
  shift 3
  local one two threads2
  one=$(seconds "$out/$name/1" "$bin" "$@" "$threads" 1)
  two=$(seconds "$out/$name/2" mpirun -n 2 "$bin" "$@" "$threads" 1)
  threads2=$(seconds "$out/$name/t2" "$bin" "$@" "$threads" 2)
  local same
  same=$(python3 scripts/same_outputs.py "$out/$name/1/$output" "$out/$name/2/$output")
  printf '| %s | %.1f | %.1f | %.2f | %.1f | %s |\n' "$name" "$one" "$two" \
    "$(echo "$one / $two" | bc -l)" "$threads2" "$same"
}
echo "| command | 1 process, 1 thread [s] | 2 ranks x 1 thread [s] | speedup | 1 process, 2 threads [s] | outputs of 1 and 2 ranks |"
echo "|---|---|---|---|---|---|"
row evaluate eval.json --threads evaluate --family motion --methods bb:100,ilp:100,gauss:100,nn:100 --tasks 1000 --json eval.json
row dataset data.obsds --threads dataset --family sensor --protocol family --instances 240 --validation-instances 20 --labels 4 --label-frames 8 --seed 1 --out data.obsds
row plan plan.json --threads plan --scene "$PWD/scenarios/scenes/sensor_field.yaml" --methods bb,gauss,nn --planner RRTConnect --repetitions 60 --json plan.json
"$bin" dataset --family sensor --protocol family --instances 200 --validation-instances 20 --labels 0 --seed 1 --out "$out/train.obsds" 2>/dev/null
row train m.obsnn --threads train --data "$out/train.obsds" --out m.obsnn --steps 300 --batch 128 --seed 1 --validate-every 1000 --validation-tasks 50 --d-model 32 --heads 2 --layers 1 --ff 64 --head-hidden 64 --input whiten-scale --output support --visible-min 30 --visible-max 200
