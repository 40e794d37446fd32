#!/usr/bin/env bash
# A larger training set (issue 26, docs/results.md "A larger training set"): family F's model
# trained as shipped (its manifest's dataset and train commands) but on N instances instead of
# 1,000, into datasets/larger/; evaluated by the ablation's yardstick (certified, evaluation seed
# 1, 1000 tasks per alpha) and by the gap's evaluation (seeds 2 and 3, 300 tasks, with the
# oracle); then scripts/larger_set.py records docs/results/larger/{larger.json,larger.md} and the
# variant's identity (docs/results/larger/variants.json).
# Usage: scripts/larger_set.sh [F ...]   (default: sensor; N = OBSPACE_LARGER_INSTANCES, 3000;
#   OBSPACE_LARGER_STEPS = training steps, the manifest's (4000) unless set: a longer training's
#   files are named ..._covN_stepsS)
# Run alone on the machine after scripts/build.sh (sensor about 6 minutes, behavior about 30,
# most of it its dataset; 12,000 steps add about 10 minutes a family); a dataset or model
# already in datasets/larger/ is kept.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
n=${OBSPACE_LARGER_INSTANCES:-3000}
steps=${OBSPACE_LARGER_STEPS:-}
tag=cov$n${steps:+_steps$steps}
families=("$@")
[[ ${#families[@]} -gt 0 ]] || families=(sensor)
out=docs/results/larger
mkdir -p "$out" datasets/larger/models
began=$(date +%s)
source scripts/family_runs.sh
for f in "${families[@]}"; do
  manifest=scenarios/models/${f}_family.obsnn.json
  data=datasets/larger/${f}_cov$n.obsds
  model=datasets/larger/models/${f}_family_$tag.obsnn
  if [[ ! -f $data ]]; then
    cmd=$(command_of "$manifest" dataset_command --instances "$n" --out "$data")
    "$bin" ${cmd#build/bin/obspace } >/dev/null
  fi
  echo "larger_set: $f dataset ($(($(date +%s) - began)) s)" >&2
  if [[ ! -f $model ]]; then
    cmd=$(command_of "$manifest" train_command --data "$data" --out "$model" \
      --checkpoint "$model.ckpt" ${steps:+--steps "$steps"})
    "$bin" ${cmd#build/bin/obspace } >/dev/null 2>"$model.log"
    rm -rf "$model.ckpt"
  fi
  echo "larger_set: $f trained ($(($(date +%s) - began)) s)" >&2
  yardstick_run "$f" "$out/yardstick_${f}_$tag.json" --nn-model "$model"
  for s in 2 3; do
    gap_run "$f" "$s" "$out/${f}_${tag}_seed$s.json" --nn-model "$model"
  done
  echo "larger_set: $f evaluated ($(($(date +%s) - began)) s)" >&2
done
python3 scripts/larger_set.py --wall-s $(($(date +%s) - began)) --run "${families[*]} $tag"
