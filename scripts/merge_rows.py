#!/usr/bin/env python3
"""Replaces the rows of some methods in a recorded evaluation JSON with those of a new run of the
same command restricted to those methods (each method's tasks, draws and calibration streams do
not depend on which other methods run, so the other rows stay valid).

Usage: merge_rows.py RECORDED.json NEW.json
The methods of NEW.json's rows replace theirs in RECORDED.json; `merged_runs` records the file.
"""
import json
import sys

recorded_path, new_path = sys.argv[1:3]
recorded = json.load(open(recorded_path))
new = json.load(open(new_path))
for key in ("family", "protocol", "seed", "truth", "instances", "certify_delta",
            "certify_confidence_delta", "calibration_instances"):
    if recorded.get(key) != new.get(key):
        sys.exit(f"{key} differs: {recorded.get(key)} against {new.get(key)}")
methods = {r["method"] for r in new["rows"]}
by_key = {(r["method"], r["samples"], r["alpha"]): r for r in new["rows"]}
rows = []
for r in recorded["rows"]:
    k = (r["method"], r["samples"], r["alpha"])
    if r["method"] in methods:
        if k not in by_key:
            sys.exit(f"new run lacks {k}")
        rows.append(by_key[k])
    else:
        rows.append(r)
recorded["rows"] = rows
recorded.setdefault("merged_runs", []).append(
    {"methods": sorted(methods), "wall_s": new.get("wall_s")})
with open(recorded_path, "w") as out:
    json.dump(recorded, out, indent=2)
    out.write("\n")
