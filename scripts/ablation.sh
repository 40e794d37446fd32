#!/usr/bin/env bash
# The nn ablation (docs/learning.md): trains each variant of the recipe (datasets/ablation/, not
# shipped), certifies and evaluates it with the yardstick's command, and records each variant's
# identity and the exact commands that made it in docs/results/ablation/variants.json. The
# classical yardstick is docs/results/F_family_certified_conditional.json (same seed, tasks,
# truth and calibration: each method's rows do not depend on the other methods of a run); the
# final row is the shipped family model; cross_M_on_F is the shipped model of M on family F.
#
# Usage: scripts/ablation.sh [shipped] [variants]   (default: both)
#   shipped   the rows of the shipped models: final_F.json and cross_M_on_F.json (minutes)
#   variants  the trained variants a*_F.json and variants.json (about 90 minutes on the 2-core
#             machine: the labelled datasets and training dominate; datasets are kept)
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
data=datasets/ablation
models=$data/models
res=docs/results/ablation
parts=("$@")
[[ ${#parts[@]} -gt 0 ]] || parts=(shipped variants)
mkdir -p "$models" "$res"

dataset() {  # dataset NAME FAMILY ARGS...: datasets/ablation/NAME_FAMILY.obsds, once
  local name=$1 family=$2
  shift 2
  local out=$data/${name}_$family.obsds
  [[ -f $out ]] || "$bin" dataset --family "$family" --protocol family --validation-instances 30 \
    --seed 1 "$@" --out "$out" >&2
  echo "$out"
}

# The evaluation of every row: certified (conditional rule, delta 0.05, K = 100), 1000 tasks.
evaluate() {  # evaluate OUT FAMILY ALPHAS ARGS...
  local out=$1 family=$2 alphas=$3
  shift 3
  "$bin" evaluate --family "$family" --protocol family --methods nn:100 --alphas "$alphas" \
    --certify 0.05 --tasks 1000 --truth 20000 --seed 1 "$@" --json "$out" > /dev/null
}

small=(--d-model 32 --heads 2 --layers 1 --ff 64 --head-hidden 64)
common=(--threads 2 --seed 1 --validate-every 1000 --validation-tasks 200)
variants=()
row() {  # row NAME FAMILIES DATASET_KIND TRAIN_ARGS...
  local name=$1 families=$2 kind=$3
  shift 3
  for family in $families; do
    local d
    case $kind in
      labels200) d=$(dataset labels200 "$family" --instances 200) ;;
      cov200) d=$(dataset cov200 "$family" --instances 200 --labels 0) ;;
      cov1000) d=$(dataset cov1000 "$family" --instances 1000 --labels 0) ;;
    esac
    local model=$models/${name}_$family.obsnn
    echo "== $name $family" >&2
    "$bin" train --data "$d" --out "$model" "${common[@]}" "$@" >&2
    evaluate "$res/${name}_$family.json" "$family" 0.8,0.9,0.95 --nn-model "$model"
    variants+=("$name:$family:$model")
  done
}

part_variants() {
  rm -f "$res"/a*_*.json "$res/variants.json"
  row a0_paper_recipe "motion sensor behavior" labels200 --steps 3000 --batch 64
  row a1_whiten_quad_mse "motion sensor behavior" labels200 --steps 2000 --batch 64 "${small[@]}" \
    --input whiten --output quad
  row a2_gauss_prior motion cov200 --steps 0 "${small[@]}" --input whiten --output support
  row a3_whiten_support_coverage motion cov200 --steps 3000 --batch 64 "${small[@]}" \
    --input whiten --output support
  row a3b_paper_size_net_600_steps motion cov200 --steps 600 --batch 64 --input whiten \
    --output support
  row a4_scale_inputs motion cov200 --steps 2000 --batch 64 "${small[@]}" --input whiten-scale \
    --output support
  row a5_1000_instances "motion sensor behavior" cov1000 --steps 2000 --batch 64 "${small[@]}" \
    --input whiten-scale --output support
  row a6_longer "motion sensor" cov1000 --steps 4000 --batch 128 "${small[@]}" \
    --input whiten-scale --output support
  write_variants
}

part_shipped() {
  rm -f "$res"/final_*.json "$res"/cross_*.json
  for family in motion sensor behavior; do
    echo "== final $family" >&2
    evaluate "$res/final_$family.json" "$family" 0.8,0.9,0.95
    for model in motion sensor behavior; do
      [[ $model == "$family" ]] && continue
      echo "== cross $model on $family" >&2
      # Another family's model, measured as it is: its fit check (a guard against exactly this
      # use) is off, so the transfer is measured rather than refused.
      evaluate "$res/cross_${model}_on_$family.json" "$family" 0.9 \
        --nn-model "scenarios/models/${model}_family.obsnn" --nn-other-family --nn-fit-check off
    done
  done
}

write_variants() {
  python3 - "${variants[@]}" <<'PY'
import json, os, sys
out = {"about": "The ablation's trained variants (not shipped; scripts/ablation.sh remakes them "
                "into datasets/ablation/): each row's model, its identity and the commands that "
                "made it.", "variants": {}}
for entry in sys.argv[1:]:
    name, family, model = entry.split(":")
    m = json.load(open(model + ".json"))
    out["variants"][f"{name}_{family}"] = {
        "row": name, "family": family, "file": model,
        "model_fnv1a64": "%016x" % m["model_fnv1a64"],
        "dataset_command": m["dataset_command"], "train_command": m["train_command"],
        "train_s": m["train_s"]}
with open("docs/results/ablation/variants.json", "w") as f:
    json.dump(out, f, indent=2, sort_keys=True)
    f.write("\n")
PY
}

for part in "${parts[@]}"; do
  case $part in
    shipped) part_shipped ;;
    variants) part_variants ;;
    *) echo "ablation.sh: unknown part '$part' (shipped variants)" >&2; exit 2 ;;
  esac
done
