#!/usr/bin/env bash
# The README's main command: builds if needed, then compares every classical generator on the
# bundled example sample file.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >/dev/null
exec build/bin/obspace compare --input scenarios/examples/motion_arc_2000.csv "$@"
