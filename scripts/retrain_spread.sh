#!/usr/bin/env bash
# The retraining spread (docs/results.md, "The retraining spread"): each shipped family model
# (training seed 1) trained again with training seeds 2 and 3, from the same dataset and with its
# manifest's train_command otherwise, into datasets/retrain/models/; the three evaluated like
# scripts/oracle_gap.sh evaluates nn (certified correctness: delta 0.05, the conditional rule,
# K = 100; 300 test tasks per alpha, truth 20,000, with the oracle) on evaluation seeds 2 and 3;
# then scripts/retrain_spread.py records the retrained models' identities
# (docs/results/retrain/variants.json) and gap(nn) per training seed with its spread
# (docs/results/retrain/spread.{json,md}). Run alone on the machine after scripts/build.sh
# (about 50 minutes; a model or dataset already there is kept).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/results/retrain
models=datasets/retrain/models
mkdir -p "$out" "$models"
began=$(date +%s)
# A manifest's command, optionally with --seed, --out and --checkpoint replaced (the caller runs
# it with this build's binary in place of the recorded build/bin/obspace).
command_of() {  # manifest key [seed out]
  python3 - "$@" <<'PY'
import json, re, sys
c = json.load(open(sys.argv[1]))[sys.argv[2]]
if len(sys.argv) > 3:
    c = re.sub(r"--seed \d+", "--seed " + sys.argv[3], c)
    c = re.sub(r"--out \S+", "--out " + sys.argv[4], c)
    c = re.sub(r"--checkpoint \S+", "--checkpoint " + sys.argv[4] + ".ckpt", c)
print(c)
PY
}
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
      cmd=$(command_of "$manifest" train_command "$seed" "$model")
      "$bin" ${cmd#build/bin/obspace } >/dev/null 2>"$model.log"
      rm -rf "$model.ckpt"
    fi
    echo "retrain: $f seed $seed trained ($(($(date +%s) - began)) s)" >&2
    for eval_seed in 2 3; do
      "$bin" evaluate --family "$f" --protocol family --methods nn:100,oracle \
        --alphas 0.8,0.9,0.95 --certify 0.05 --tasks 300 --truth 20000 --seed "$eval_seed" \
        --nn-model "$model" --json "$out/${f}_train${seed}_seed$eval_seed.json" >/dev/null
    done
    echo "retrain: $f seed $seed evaluated ($(($(date +%s) - began)) s)" >&2
  done
done
python3 scripts/retrain_spread.py --wall-s $(($(date +%s) - began)) --command "scripts/retrain_spread.sh"
