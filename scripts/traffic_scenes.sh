#!/usr/bin/env bash
# Writes the bundled traffic scenes (scenarios/scenes/traffic_*.yaml): scene 1 of the traffic
# generator with its default parameters, holonomic and fixed-wing (docs/planning.md, "Traffic
# scenes"). The sweep (scripts/traffic_sweep.sh) generates its scenes the same way.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=${OBSPACE_BIN:-build/bin/obspace}
"$bin" scene --traffic --number 1 --out scenarios/scenes/traffic_1.yaml
"$bin" scene --traffic --number 1 --fixed-wing --out scenarios/scenes/traffic_fw_1.yaml
