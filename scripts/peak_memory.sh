#!/usr/bin/env bash
# Peak memory (maximum resident set size, GNU time -v) and wall time of each main command, as
# docs/performance.md records them. Run alone on the machine, after scripts/build.sh.
# Usage: scripts/peak_memory.sh [--json FILE] [OUT_DIR]   (about 4 minutes; prints a Markdown
#        table, and with --json writes the rows there: docs/performance/peak_memory.json)
set -euo pipefail
cd "$(dirname "$0")/.."
json=""
if [[ ${1:-} == --json ]]; then
  json=$2
  shift 2
fi
out=${1:-$(mktemp -d)}
mkdir -p "$out"
bin=build/bin/obspace
rows="$out/rows.tsv"
: >"$rows"
measure() {
  local name=$1
  shift
  /usr/bin/time -v "$@" >"$out/$name.out" 2>"$out/$name.err" || { tail -3 "$out/$name.err" >&2; exit 1; }
  local rss wall
  rss=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$out/$name.err")
  wall=$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$out/$name.err")
  printf '| %s | `%s` | %.0f | %s |\n' "$name" "${*#build/bin/}" "$((rss / 1024))" "$wall"
  printf '%s\t%s\t%s\t%s\n' "$name" "${*#build/bin/}" "$rss" "$wall" >>"$rows"
}
"$bin" example --n 150 --seed 1 >"$out/s150.csv"
echo "| command | invocation | peak RSS [MiB] | wall [m:s] |"
echo "|---|---|---|---|"
measure generate-ilp "$bin" generate --input scenarios/examples/motion_arc_2000.csv --method ilp --alpha 0.9
measure generate-optimal "$bin" generate --input scenarios/examples/motion_arc_2000.csv --method optimal --alpha 0.9
measure generate-nn "$bin" generate --input "$out/s150.csv" --method nn --family motion --alpha 0.9
measure evaluate-paper "$bin" evaluate --family motion --methods bb:100,ilp:100,gauss:100,nn:100 --tasks 100 --threads 2 --json "$out/eval.json"
measure dataset "$bin" dataset --family sensor --protocol family --instances 1000 --validation-instances 30 --labels 0 --seed 1 --threads 2 --out "$out/sensor_cov1000.obsds"
measure train "$bin" train --data "$out/sensor_cov1000.obsds" --out "$out/m.obsnn" --steps 200 --batch 128 --threads 2 --seed 1 --validate-every 1000 --validation-tasks 200 --d-model 32 --heads 2 --layers 1 --ff 64 --head-hidden 64 --input whiten-scale --output support --visible-min 30 --visible-max 200 --fit-tasks 0
measure plan "$bin" plan --scene scenarios/scenes/sensor_field.yaml --threads 2 --json "$out/plan.json"
if [[ -n $json ]]; then
  python3 - "$rows" "$json" <<'PY'
import json, sys
sys.path.insert(0, "scripts")
from built import built, provenance
rows = []
for line in open(sys.argv[1]):
    name, invocation, rss_kib, wall = line.rstrip("\n").split("\t")
    rows.append({"name": name, "invocation": invocation, "peak_rss_mib": int(rss_kib) / 1024,
                 "wall": wall})
# The revision the binary was built from (what made the numbers), as the other recorders take it.
out = {"rows": rows,
       "provenance": provenance(built("build/bin/obspace"), "scripts/peak_memory.sh --json " + sys.argv[2],
                                ("motion_family.obsnn", "sensor_family.obsnn"))}
with open(sys.argv[2], "w") as f:
    json.dump(out, f, indent=2)
    f.write("\n")
PY
fi
