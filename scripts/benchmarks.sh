#!/usr/bin/env bash
# The recorded performance numbers (docs/performance.md): every obspace_bench benchmark, 3
# repetitions of at least 1 s each (medians reported), to docs/performance/bench.json, and the
# peak memory of the main commands (scripts/peak_memory.sh) to docs/performance/peak_memory.json.
# Run alone on the machine, after scripts/build.sh (a few minutes).
#
# Usage: scripts/benchmarks.sh [--bin DIR] [--filter REGEX] [--out FILE] [--no-memory]
#   --bin DIR      the binaries (obspace_bench, obspace) of another build, e.g. an older
#                  revision's for a before/after comparison on the same machine and day
#   --filter REGEX only these benchmarks (Google Benchmark's --benchmark_filter)
#   --out FILE     instead of docs/performance/bench.json
#   --no-memory    skip the peak-memory table
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin filter="" out=docs/performance/bench.json memory=1
while [[ $# -gt 0 ]]; do
  case $1 in
    --bin) bin=$2; shift 2 ;;
    --filter) filter=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --no-memory) memory=0; shift ;;
    *) echo "benchmarks.sh: unknown option '$1'" >&2; exit 2 ;;
  esac
done
mkdir -p "$(dirname "$out")"
args=(--benchmark_min_time=1 --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
      --benchmark_out_format=json "--benchmark_out=$out")
[[ -z $filter ]] || args+=("--benchmark_filter=$filter")
"$bin/obspace_bench" "${args[@]}" > /dev/null
export BENCH_OUT=$out BENCH_BIN=$bin BENCH_ARGS="${args[*]}"
python3 - <<'PY'
import json, os, sys
sys.path.insert(0, "scripts")
from built import built, provenance
path = os.environ["BENCH_OUT"]
d = json.load(open(path))
# The nn benchmarks run the shipped motion models (apps/bench/bench_main.cpp).
d["provenance"] = provenance(built(os.environ["BENCH_BIN"] + "/obspace"),
                             os.environ["BENCH_BIN"] + "/obspace_bench " + os.environ["BENCH_ARGS"],
                             ("motion_paper.obsnn", "motion_family.obsnn"))
json.dump(d, open(path, "w"), indent=2)
open(path, "a").write("\n")
PY
[[ $memory == 0 ]] || scripts/peak_memory.sh --json docs/performance/peak_memory.json > /dev/null
