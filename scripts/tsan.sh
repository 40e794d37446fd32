#!/usr/bin/env bash
# ThreadSanitizer run of obspace's multi-threaded paths (docs/reliability.md records its output):
# the four-thread checker/validator tests, the worker-pool tests, and the CLI's threaded
# commands: evaluate with 2 threads (nn batched inference from the workers), dataset with 2
# threads, plan's flight pool with 2 threads. Builds build-tsan/ (the `tsan` preset) first.
# Usage: scripts/tsan.sh            (about 25 minutes on 2 cores, most of it the build)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
if [[ ! -f build-tsan/build.ninja ]]; then
  cmake --preset tsan >build-tsan-configure.log 2>&1 || { cat build-tsan-configure.log >&2; exit 1; }
fi
cmake --build --preset tsan --target obspace obspace_core_tests obspace_collision_tests \
  obspace_learned_tests obspace_scenarios_tests obspace_experiments_tests
export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/tests/sanitizers/tsan.supp"
bin=build-tsan/bin
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
step() { echo "tsan: $*" >&2; "$@" >"$tmp/out" 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }; }
step "$bin/obspace_collision_tests" --gtest_filter='Concurrency.*'
step "$bin/obspace_experiments_tests" --gtest_filter='Workers.*'
step "$bin/obspace_core_tests" --gtest_filter='Parallel.*:Jobs.*'
step "$bin/obspace_learned_tests" --gtest_filter='Generators.SameSeedSameOutputAcrossThreads'
step "$bin/obspace_scenarios_tests" --gtest_filter='Evaluation.DeterministicAcrossThreadsAndMethodLists'
step "$bin/obspace" evaluate --family sensor --protocol family --instances 4 \
  --methods nn:100,ilp:100,gauss:100,multi:100 --alphas 0.8,0.9 --tasks 8 --truth 4000 \
  --pool 4000 --threads 2 --json "$tmp/eval.json"
step "$bin/obspace" dataset --family motion --protocol family --instances 6 \
  --validation-instances 2 --pool 300 --label-truth 500 --label-frames 2 --labels 1 \
  --threads 2 --out "$tmp/d.obsds"
step "$bin/obspace" plan --scene tests/data/scene_small.yaml --methods nn,bb --threads 2 \
  --json "$tmp/plan.json"
step "$bin/obspace" plan --scene tests/data/scene_moving.yaml --methods gauss --threads 2 \
  --json "$tmp/plan_moving.json"
echo "tsan: every step clean (no ThreadSanitizer report)" >&2
