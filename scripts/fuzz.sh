#!/usr/bin/env bash
# Builds the libFuzzer targets with clang 14 (the `fuzz` preset, build-fuzz/) and runs each one.
# Usage: scripts/fuzz.sh [SECONDS_PER_TARGET | -runs=N] [TARGET...]
#   scripts/fuzz.sh 20            CI: every target for 20 s from its seed corpus
#   scripts/fuzz.sh -runs=1000000 the long runs of docs/reliability.md (by hand)
# New inputs that reach new code go to build-fuzz/corpus/<target> (the seed corpus under
# tests/fuzz/corpus is only read); a crash, leak, timeout or sanitizer report stops the run,
# leaves the input in build-fuzz/findings/ and fails.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
limit=${1:-20}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(csv scene model dataset generators)
if [[ ! -f build-fuzz/build.ninja ]]; then
  cmake --preset fuzz >build-fuzz-configure.log 2>&1 || { cat build-fuzz-configure.log >&2; exit 1; }
fi
cmake --build --preset fuzz --target "${targets[@]/#/fuzz_}"
if [[ $limit == -runs=* ]]; then run_limit=("$limit"); else run_limit=(-max_total_time="$limit"); fi
mkdir -p build-fuzz/findings
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t"
  max_len=4096
  [[ $t == model ]] && max_len=70000
  echo "fuzz: $t (${run_limit[*]})" >&2
  log="build-fuzz/findings/$t.log"
  if ! build-fuzz/bin/fuzz_"$t" "${run_limit[@]}" -max_len=$max_len -timeout=10 -rss_limit_mb=4096 \
    -seed=1 -print_final_stats=1 -artifact_prefix="build-fuzz/findings/$t-" \
    "build-fuzz/corpus/$t" "tests/fuzz/corpus/$t" >"$log" 2>&1; then
    tail -n 60 "$log" >&2
    echo "fuzz: $t found a problem; the input is in build-fuzz/findings/ (log: $log)" >&2
    exit 1
  fi
  grep -E '^(Done|stat::(number_of_executed_units|average_exec_per_sec|new_units_added|peak_rss_mb))' "$log" >&2
done
