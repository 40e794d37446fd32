#!/usr/bin/env bash
# The recorded performance numbers (docs/performance.md): every obspace_bench benchmark, 3
# repetitions of at least 1 s each (medians reported), to docs/performance/bench.json, and the
# peak memory of the main commands (scripts/peak_memory.sh) to docs/performance/peak_memory.json.
# Run alone on the machine, after scripts/build.sh (a few minutes).
set -euo pipefail
cd "$(dirname "$0")/.."
mkdir -p docs/performance
build/bin/obspace_bench --benchmark_min_time=1 --benchmark_repetitions=3 \
  --benchmark_report_aggregates_only=true --benchmark_out_format=json \
  --benchmark_out=docs/performance/bench.json > /dev/null
python3 - <<'PY'
import json, subprocess
path = "docs/performance/bench.json"
d = json.load(open(path))
# The revision and version the binaries were built from (what made the numbers), not the
# checkout's HEAD now; the nn benchmarks run the shipped motion models (apps/bench/bench_main.cpp).
models_json = json.loads(subprocess.run(["build/bin/obspace", "models", "--json", "-"],
                                        capture_output=True, text=True).stdout)
built = models_json["provenance"]
rev, dirty, version = built["revision"], built["dirty"], built["obspace_version"]
ids = models_json["identities"]
models = [{"name": n, "fnv1a64": ids[n]["model_fnv1a64"], "family": ids[n]["family"],
           "protocol": ids[n]["protocol"]} for n in ("motion_paper.obsnn", "motion_family.obsnn")]
d["provenance"] = {"obspace_version": version, "revision": rev, "dirty": dirty,
                   "command": "build/bin/obspace_bench --benchmark_min_time=1 "
                              "--benchmark_repetitions=3 --benchmark_report_aggregates_only=true "
                              "--benchmark_out_format=json --benchmark_out=docs/performance/bench.json",
                   "seeds": {}, "generators": [], "models": models}
json.dump(d, open(path, "w"), indent=2)
open(path, "a").write("\n")
PY
scripts/peak_memory.sh --json docs/performance/peak_memory.json > /dev/null
