#!/usr/bin/env bash
# Two tries of issue 26 on the three trainings of each family model (docs/results.md, "Selection
# and ensembles"), after scripts/retrain_spread.sh has trained them:
# - selection: each training (seed 1 shipped, 2 and 3 in datasets/retrain/models/) measured by
#   the ablation's yardstick on evaluation seed 1 (certified, 1000 tasks per alpha), the seed that
#   chose the shipped models; scripts/retrain_tries.py picks the best and reads its gap on
#   evaluation seeds 2 and 3 from docs/results/retrain/spread.json;
# - the ensemble of the three (nn's option ensemble: the Minkowski mean of their spaces), measured
#   by the same yardstick and by the gap's evaluation (seeds 2 and 3, with the oracle), and its
#   speed (obspace_bench nnEnsemble against bb).
# Writes docs/results/retrain/yardstick_*.json, *_ensemble_seed*.json, ensemble_bench.json and
# tries.{json,md}. Run alone on the machine after scripts/build.sh (20-25 minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/results/retrain
models=datasets/retrain/models
began=$(date +%s)
source scripts/family_runs.sh
for f in sensor behavior motion; do
  members=(scenarios/models/${f}_family.obsnn $models/${f}_family_seed2.obsnn
           $models/${f}_family_seed3.obsnn)
  for m in "${members[@]}"; do
    [[ -f $m ]] || { echo "retrain_tries: $m is missing: run scripts/retrain_spread.sh" >&2; exit 1; }
  done
  ensemble=(--nn-model "${members[0]}" --nn-ensemble "${members[1]},${members[2]}")
  for k in 1 2 3; do
    yardstick_run "$f" "$out/yardstick_train${k}_$f.json" --nn-model "${members[$((k - 1))]}"
  done
  yardstick_run "$f" "$out/yardstick_ensemble_$f.json" "${ensemble[@]}"
  for s in 2 3; do
    gap_run "$f" "$s" "$out/${f}_ensemble_seed$s.json" "${ensemble[@]}"
  done
  echo "retrain_tries: $f done ($(($(date +%s) - began)) s)" >&2
done
"${OBSPACE_BENCH:-build/bin/obspace_bench}" --benchmark_filter='nnEnsemble|generator/bb/100$' \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
  --benchmark_out="$out/ensemble_bench.json" --benchmark_out_format=json >/dev/null
python3 scripts/retrain_tries.py --wall-s $(($(date +%s) - began))
