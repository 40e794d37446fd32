#!/usr/bin/env python3
"""Writes a model's measured quality into its manifest (the `evaluation` block that CTest's
ShippedModel.ReproducesItsRecordedQuality re-measures on a short run).

Usage: record_model_quality.py MODEL.obsnn.json EVALUATION.json "COMMAND"
EVALUATION.json: `obspace evaluate --methods nn:100 ... --json` of the model's family and protocol.
"""
import json
import sys

manifest_path, evaluation_path, command = sys.argv[1:4]
manifest = json.load(open(manifest_path))
ev = json.load(open(evaluation_path))
rows = sorted((r for r in ev["rows"] if r["method"] == "nn"), key=lambda r: r["alpha"])
manifest["evaluation"] = {
    "command": command,
    "tasks": rows[0]["tasks"],
    "truth": ev["truth"],
    "instances": ev["instances"],
    "alphas": [r["alpha"] for r in rows],
    "mae_pp": [r["mae_pp"] for r in rows],
    "correctness": [r["correctness"] for r in rows],
}
with open(manifest_path, "w") as out:
    json.dump(manifest, out, indent=2)
    out.write("\n")
