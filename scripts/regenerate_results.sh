#!/usr/bin/env bash
# Regenerates every recorded result from the shipped models and the committed code: the
# certificates, the evaluation tables and figures, the planning scenes, the ablation, the
# benchmarks, the models' recorded quality and the tables and numbers in README.md and docs/.
#
# Usage: scripts/regenerate_results.sh [PART ...]   (default: every part, in this order)
#   certificates  scenarios/certificates/ (scripts/make_certificates.sh) and the track
#                 certificates scenarios/certificates/track/ (scripts/track_certificates.sh)
#   evaluation    docs/results/*.json, *.md, docs/img/eval_*.png, docs/results.md, the README's
#                 compare table (docs/results/compare_motion_arc.json), the oracle gap
#                 (docs/results/oracle/, scripts/oracle_gap.sh), and each
#                 shipped model's recorded quality (its manifest's `evaluation`); its three
#                 pieces run alone too, in this order: quality (the compare table and the
#                 models' quality), certified (the certified and calibrated tables),
#                 classical (the classical tables and figures, the oracle and the gap)
#   figures       docs/img/family_*.png, docs/img/nn_family_behavior.png, docs/img/python_example.png
#   planning      docs/planning/ (every bundled scene; multi-part and certified variants; the
#                 holonomic and fixed-wing traffic sweeps; the risk-budget sweeps and scenes,
#                 scripts/risk_sweep.sh and risk_scenes.sh, the airspace scenes,
#                 scripts/airspace_scenes.sh and, with aircraft, airspace_aircraft.sh,
#                 closed loop against open loop,
#                 scripts/closed_loop.sh, culling by the reachable region against none,
#                 scripts/cull_scenes.sh, batched nn spaces, scripts/batch_spaces.sh, and
#                 the track certificates' coverage on fresh
#                 instances, scripts/track_coverage.py, and on 2,000 fresh motion instances)
#   ablation      docs/results/ablation/ (variants trained into datasets/ablation/, their
#                 identities recorded in docs/results/ablation/variants.json) and the
#                 retraining spread, docs/results/retrain/ (scripts/retrain_spread.sh: models
#                 in datasets/retrain/models/, identities in docs/results/retrain/variants.json)
#                 with the selection and ensemble tries (scripts/retrain_tries.sh), and
#                 a larger training set, docs/results/larger/ (scripts/larger_set.sh)
#   performance   docs/performance/*.json (Google Benchmark; run alone on the machine) and
#                 docs/results/python_bench.json (python/bench/bench_python.py)
#   docs          the generated tables and values of README.md and docs/*.md (scripts/doc_tables.py)
# Each part's wall time goes to docs/results/regeneration.json. Build first (scripts/build.sh);
# run on an otherwise idle machine: planning budgets and benchmarks are timed. A result knowingly
# left for later is listed, with the reason, in scripts/pending_results.json (drop its entry once
# regenerated: scripts/check_recorded.py fails on a listed file that carries a provenance).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
export OBSPACE_BIN=$bin
parts=("$@")
[[ ${#parts[@]} -gt 0 ]] || parts=(certificates evaluation figures planning ablation performance docs)

record() {  # record PART SECONDS
  python3 - "$1" "$2" <<'PY'
import json, os, sys, time
sys.path.insert(0, "scripts")
from built import built, revision_text
path = "docs/results/regeneration.json"
d = json.load(open(path)) if os.path.exists(path) else {"parts": {}}
rev = revision_text(built(os.environ["OBSPACE_BIN"]))  # the binary's, not the checkout's HEAD
# The evaluation part's pieces run alone go under "pieces" (the total counts whole parts only).
group = "pieces" if sys.argv[1] in ("quality", "certified", "classical") else "parts"
d.setdefault(group, {})[sys.argv[1]] = {"wall_s": float(sys.argv[2]), "revision": rev,
                                        "date": time.strftime("%Y-%m-%d", time.gmtime())}
d["command"] = "scripts/regenerate_results.sh PART"
d["total_wall_s"] = sum(p["wall_s"] for p in d["parts"].values())
with open(path, "w") as f:
    json.dump(d, f, indent=2, sort_keys=True)
    f.write("\n")
PY
}

evaluate() {  # evaluate NAME ARGS...: docs/results/NAME.json (and .md)
  local name=$1
  shift
  echo "== evaluate $name" >&2
  "$bin" evaluate "$@" --seed 1 --json "docs/results/$name.json" \
    --markdown "docs/results/$name.md" > /dev/null
}

part_certificates() {
  scripts/make_certificates.sh
  scripts/track_certificates.sh
}

part_evaluation() {  # the short runs first: the models' recorded quality and the certified tables
  part_quality
  part_certified
  part_classical
}

part_quality() {  # the README's compare table and each shipped model's recorded quality
  echo "== compare motion_arc_2000" >&2
  "$bin" compare --input scenarios/examples/motion_arc_2000.csv \
    --json docs/results/compare_motion_arc.json > /dev/null
  local family protocol
  for family in motion behavior sensor; do
    for protocol in paper family; do
      evaluate "${family}_${protocol}_nn" --family "$family" --protocol "$protocol" \
        --methods nn:100 --tasks 1000 --truth 100000
      python3 scripts/record_model_quality.py "scenarios/models/${family}_${protocol}.obsnn.json" \
        "docs/results/${family}_${protocol}_nn.json" \
        "build/bin/obspace evaluate --family $family --protocol $protocol --methods nn:100 --tasks 1000 --truth 100000 --seed 1 --json docs/results/${family}_${protocol}_nn.json"
    done
  done
}

part_certified() {  # the certified tables
  local certified=gauss:100,hotelling:100,ilp:100,bb:100,nn:100,tolerance:100,multi:100,multi-gauss:100,multi-nn:100
  for family in motion behavior sensor; do
    evaluate "${family}_family_certified_conditional" --family "$family" --protocol family \
      --methods "$certified" --alphas 0.8,0.9,0.95 --tasks 1000 --truth 20000 --certify 0.05
    evaluate "${family}_family_certified" --family "$family" --protocol family \
      --methods "$certified" --alphas 0.8,0.9,0.95 --tasks 1000 --truth 20000 --certify 0.05 \
      --certify-rule marginal
    evaluate "${family}_family_calibrated" --family "$family" --protocol family \
      --methods nn:100,gauss:100,bb:100,ilp:100 --tasks 1000 --truth 100000 \
      --calibrate-to 0.99 --calibration-tasks 200
  done
  python3 scripts/results_tables.py
}

part_classical() {  # the classical tables and figures, the oracle and the gap
  local counts
  for family in motion behavior sensor; do
    if [[ $family == behavior ]]; then counts=(300 6000 30000); else counts=(100 2000 10000); fi
    local classical="bb:${counts[0]},bb:${counts[1]},ilp:${counts[0]},ilp:${counts[1]},optimal:${counts[2]},gauss:100"
    for protocol in paper family; do
      evaluate "${family}_${protocol}" --family "$family" --protocol "$protocol" \
        --methods "$classical" --tasks 1000 --truth 100000 \
        --figure "docs/img/eval_${family}_${protocol}.png" --figure-alpha 0.9
    done
  done
  scripts/oracle_gap.sh  # the oracle and the gap, on evaluation seeds 2 and 3
  python3 scripts/results_tables.py
}

part_figures() {
  for family in motion behavior sensor; do
    "$bin" sample --family "$family" --n 20000 --png "docs/img/family_$family.png" > /dev/null
  done
  "$bin" evaluate --family behavior --protocol family --methods nn:100,ilp:100,gauss:100 \
    --alphas 0.9 --tasks 1 --instances 1 --truth 20000 --seed 1 \
    --figure docs/img/nn_family_behavior.png > /dev/null
  PYTHONPATH=build/python /usr/bin/python3 python/examples/example.py \
    docs/img/python_example.png > /dev/null
}

part_planning() {
  scripts/planning_results.sh
  scripts/planning_parts.sh
  scripts/traffic_sweep.sh
  scripts/traffic_sweep.sh --fixed-wing
  scripts/risk_sweep.sh
  scripts/risk_scenes.sh
  scripts/airspace_scenes.sh
  scripts/airspace_aircraft.sh
  scripts/closed_loop.sh
  scripts/cull_scenes.sh
  scripts/batch_spaces.sh
  local fresh
  fresh=$(mktemp -d)
  scripts/track_certificates.sh --fresh "$fresh" 400
  python3 scripts/track_coverage.py "$fresh"
  rm -rf "$fresh"
  # The larger fresh draw of motion (docs/planning.md, "Risk budgets"): 2,000 instances, seed 3
  fresh=$(mktemp -d)
  "$bin" certify-track --family motion --methods bb,gauss,nn --slice 5 --horizon 140 \
    --offsets 3:3 --calibration-instances 2000 --seed 3 --out-dir "$fresh"
  python3 scripts/track_coverage.py "$fresh" track_coverage_motion_2000
  rm -rf "$fresh"
}

part_ablation() {
  scripts/ablation.sh
  scripts/retrain_spread.sh  # each family model retrained with two more seeds, and their gap
  scripts/retrain_tries.sh   # choosing among the three trainings, and their ensemble
  scripts/larger_set.sh sensor behavior  # the family models on 3,000 instances
  OBSPACE_LARGER_STEPS=12000 scripts/larger_set.sh sensor  # and trained 3x longer there
}

part_performance() {
  scripts/benchmarks.sh
  # The Python binding's overhead against the C++ calls (docs/python.md)
  PYTHONPATH=build/python /usr/bin/python3 python/bench/bench_python.py \
    --json docs/results/python_bench.json
}

part_docs() {
  python3 scripts/doc_tables.py --write
}

for part in "${parts[@]}"; do
  if ! declare -F "part_$part" > /dev/null; then
    echo "regenerate_results.sh: unknown part '$part' (certificates evaluation figures planning ablation performance docs; evaluation's pieces: quality certified classical)" >&2
    exit 2
  fi
  start=$SECONDS
  "part_$part"
  record "$part" $((SECONDS - start))
  echo "regenerate_results.sh: $part took $((SECONDS - start)) s" >&2
done
