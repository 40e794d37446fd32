#!/usr/bin/env bash
# The OMPL benchmark log from `obspace plan --ompl-log` goes through Debian's
# ompl_benchmark_statistics into the SQLite database Planner Arena reads; the database must hold
# one planner per method and one run per repetition.
set -euo pipefail
bin=$1 scene=$2 work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
"$bin" plan --scene "$scene" --methods nn,bb --repetitions 2 --episodes 1 \
  --ompl-log "$work/plan.log" > /dev/null
(cd "$work" && /usr/bin/ompl_benchmark_statistics plan.log -d plan.db > stats.out)
python3 - "$work/plan.db" <<'PY'
import sqlite3, sys
db = sqlite3.connect(sys.argv[1])
planners = sorted(r[0] for r in db.execute("SELECT name FROM plannerConfigs"))
runs = db.execute("SELECT COUNT(*) FROM runs").fetchone()[0]
cols = [r[1] for r in db.execute("PRAGMA table_info(runs)")]
print("planners", planners, "runs", runs)
assert planners == ["geometric_RRTConnect_bb", "geometric_RRTConnect_nn"], planners
assert runs == 4, runs
for c in ("flown_path_length", "arrival_time", "max_tracking_error", "validity_checks", "loss_of_separation_flights"):
    assert c in cols, (c, cols)
PY
