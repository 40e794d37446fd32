#!/usr/bin/env bash
# The retraining spread (docs/results.md, "The retraining spread"): each shipped family model
# (training seed 1) trained again with training seeds 2 and 3, from the same dataset and with its
# manifest's train_command otherwise, into datasets/retrain/models/; the three evaluated like
# scripts/oracle_gap.sh evaluates nn (certified correctness: delta 0.05, the conditional rule,
# K = 100; 300 test tasks per alpha, truth 20,000, with the oracle) on evaluation seeds 2 and 3;
# then scripts/retrain_spread.py records the retrained models' identities
# (docs/results/retrain/variants.json) and gap(nn) per training seed with its spread
# (docs/results/retrain/spread.{json,md}). Run alone on the machine after scripts/build.sh
# (about an hour; a model or dataset already there is kept).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/results/retrain
models=datasets/retrain/models
mkdir -p "$out" "$models"
began=$(date +%s)
source scripts/family_runs.sh
for f in sensor behavior motion; do
  manifest=scenarios/models/${f}_family.obsnn.json
  if [[ ! -f datasets/${f}_cov1000.obsds ]]; then
    cmd=$(command_of "$manifest" dataset_command)
    "$bin" ${cmd#build/bin/obspace } >/dev/null
  fi
  for seed in 1 2 3; do
    model=$models/${f}_family_seed$seed.obsnn
    [[ $seed == 1 ]] && model=scenarios/models/${f}_family.obsnn
    if [[ ! -f $model ]]; then
      cmd=$(command_of "$manifest" train_command --seed "$seed" --out "$model" \
        --checkpoint "$model.ckpt")
      "$bin" ${cmd#build/bin/obspace } >/dev/null 2>"$model.log"
      rm -rf "$model.ckpt"
    fi
    echo "retrain: $f seed $seed trained ($(($(date +%s) - began)) s)" >&2
    for eval_seed in 2 3; do
      gap_run "$f" "$eval_seed" "$out/${f}_train${seed}_seed$eval_seed.json" --nn-model "$model"
    done
    echo "retrain: $f seed $seed evaluated ($(($(date +%s) - began)) s)" >&2
  done
done
python3 scripts/retrain_spread.py --wall-s $(($(date +%s) - began)) --command "scripts/retrain_spread.sh"
