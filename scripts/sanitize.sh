#!/usr/bin/env bash
# The whole test suite in the Debug build with AddressSanitizer and UndefinedBehaviorSanitizer
# (the `debug` presets, build-debug/). Any finding stops the test that meets it and fails the run
# (halt_on_error; the options are in CMakePresets.json's `debug` test preset).
# Usage: scripts/sanitize.sh [ctest args]      (docs/reliability.md)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
if [[ ! -f build-debug/build.ninja ]]; then
  cmake --preset debug >build-debug-configure.log 2>&1 || { cat build-debug-configure.log >&2; exit 1; }
fi
cmake --build --preset debug
ctest --preset debug "$@"
