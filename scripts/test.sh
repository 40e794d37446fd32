#!/usr/bin/env bash
# The README's test command (and CI's): installs what is missing, builds, and runs
#   1. every test (CTest) in the Release build (build/);
#   2. every test binary again in the Debug build with ASan + UBSan (scripts/sanitize.sh);
#   3. each libFuzzer target for a short time from its seed corpus (scripts/fuzz.sh).
# OBSPACE_TEST_STAGES picks stages (default "release sanitize fuzz"); arguments go to the
# release ctest run.
set -euo pipefail
cd "$(dirname "$0")/.."
stages=${OBSPACE_TEST_STAGES:-release sanitize fuzz}
for stage in $stages; do
  start=$SECONDS
  case $stage in
    release) scripts/build.sh && python3 scripts/long_functions.py --top 15 && ctest --preset release "$@" ;;
    sanitize) scripts/sanitize.sh ;;
    fuzz) scripts/fuzz.sh "${OBSPACE_FUZZ_SECONDS:-10}" ;;
    *) echo "test.sh: unknown stage '$stage' (release, sanitize, fuzz)" >&2; exit 2 ;;
  esac
  echo "test.sh: stage $stage passed in $((SECONDS - start)) s" >&2
done
