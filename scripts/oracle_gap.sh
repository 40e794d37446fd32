#!/usr/bin/env bash
# The oracle and the gap (docs/results.md, "The oracle and the gap"): every family at certified
# correctness (delta 0.05, training-conditional rule, K = 100) on evaluation seeds the shipped
# models were neither trained nor selected on (2 and 3; seed 1 chose them), 300 test tasks per
# alpha, with the oracle references; then the gap table (scripts/oracle_gap.py) in
# docs/results/oracle/gap.{json,md}. Run alone on the machine after scripts/build.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
out=docs/results/oracle
seeds=${OBSPACE_GAP_SEEDS:-"2 3"}
mkdir -p "$out"
began=$(date +%s)
for seed in $seeds; do
  for f in behavior sensor motion; do
    "$bin" evaluate --family "$f" --protocol family \
      --methods gauss:100,ilp:100,bb:100,tolerance:100,nn:100,multi:100,multi-nn:100,oracle \
      --alphas 0.8,0.9,0.95 --certify 0.05 --tasks 300 --truth 20000 --seed "$seed" \
      --json "$out/${f}_seed$seed.json" --markdown "$out/${f}_seed$seed.md" >/dev/null
    echo "oracle gap: $f seed $seed done ($(($(date +%s) - began)) s)" >&2
  done
done
python3 scripts/oracle_gap.py "$out" --wall-s $(($(date +%s) - began)) --command "scripts/oracle_gap.sh"
