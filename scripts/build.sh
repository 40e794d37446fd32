#!/usr/bin/env bash
# Installs what is missing, then configures (once) and builds obspace in build/ (Release).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
if [[ ! -f build/build.ninja ]]; then
  cmake --preset release >build-configure.log 2>&1 || { cat build-configure.log >&2; exit 1; }
fi
cmake --build --preset release
