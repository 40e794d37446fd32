#!/usr/bin/env python3
"""A larger training set (docs/results.md, "A larger training set"), from what
scripts/larger_set.sh records in docs/results/larger/: yardstick_F_TAG.json (the ablation's
yardstick: certified, evaluation seed 1, 1000 tasks per alpha) and F_TAG_seedS.json (with the
oracle, evaluation seeds 2 and 3) of family F's model trained on N instances, TAG = covN, or
covN_stepsS for a training of S steps instead of the manifest's. Compared with the
shipped model (1,000 instances): its yardstick rows docs/results/retrain/yardstick_train1_F.json
and its gap, docs/results/retrain/spread.json (training seed 1). Cells as in
docs/results/retrain/tries.md. Writes docs/results/larger/{larger.json,larger.md,variants.json}.
"""
import argparse
import glob
import json
import os
import re
import statistics

from retrain_spread import variants
from retrain_tries import nn_rows, yardstick

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "docs", "results", "larger")
RETRAIN = os.path.join(ROOT, "docs", "results", "retrain")


def tag_of(n, steps):
    return f"cov{n}" + (f"_steps{steps}" if steps else "")


def manifest_steps(fam):
    c = json.load(open(os.path.join(ROOT, "scenarios", "models", f"{fam}_family.obsnn.json")))
    return int(re.search(r"--steps (\d+)", c["train_command"]).group(1))


def cells_of(fam, n, steps, spread):
    tag = tag_of(n, steps)
    ys = yardstick(fam, {"shipped": os.path.join(RETRAIN, f"yardstick_train1_{fam}.json"),
                         "larger": os.path.join(OUT, f"yardstick_{fam}_{tag}.json")})
    runs = [nn_rows(os.path.join(OUT, f"{fam}_{tag}_seed{s}.json")) for s in (2, 3)]
    cells = []
    for a in sorted(runs[0]):
        sp = next(c for c in spread["cells"] if c["family"] == fam and abs(c["alpha"] - a) < 1e-9)
        gap = statistics.mean(r[a]["oracle_ratio_mean"] - 1.0 for r in runs)
        best = sp["best_classical_gap"]
        cells.append({"family": fam, "instances": n, "alpha": a,
                      "steps": steps or manifest_steps(fam),
                      "yardstick_shipped": ys["shipped"][str(a)]["ratio"],
                      "yardstick_larger": ys["larger"][str(a)]["ratio"],
                      "gap_shipped": sp["gap_per_training_seed"]["1"], "gap_larger": gap,
                      "best_classical_gap": best, "larger_over_best": gap / best,
                      "correctness_larger": statistics.mean(r[a]["correctness"] for r in runs)})
    return cells


def markdown(cells):
    lines = ["| family | alpha | instances | steps | yardstick: shipped / larger | "
             "gap: shipped / larger | best classical's gap | larger / best | correctness |",
             "|---|---|---|---|---|---|---|---|---|"]
    for c in cells:
        lines.append(f"| {c['family']} | {c['alpha']:.2f} | {c['instances']:,} | {c['steps']:,} | "
                     f"{c['yardstick_shipped']:.3f} / {c['yardstick_larger']:.3f} | "
                     f"{c['gap_shipped']:.3f} / {c['gap_larger']:.3f} | "
                     f"{c['best_classical_gap']:.3f} | {c['larger_over_best']:.3f} | "
                     f"{c['correctness_larger']:.3f} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wall-s", type=float, default=None)
    ap.add_argument("--command", default="scripts/larger_set.sh")
    ap.add_argument("--run", default=None, help="this run's families and tag (its wall_s is kept "
                    "per run; larger.json's wall_s is their sum)")
    args = ap.parse_args()
    spread = json.load(open(os.path.join(RETRAIN, "spread.json")))
    found = sorted({(m.group(1), int(m.group(2)), int(m.group(3) or 0)) for m in (
        re.match(r"yardstick_(\w+?)_cov(\d+)(?:_steps(\d+))?\.json$", os.path.basename(p))
        for p in glob.glob(os.path.join(OUT, "yardstick_*.json"))) if m})
    if not found:
        raise SystemExit(f"larger_set: no yardstick_F_covN.json in {OUT}")
    old = os.path.join(OUT, "larger.json")
    walls = json.load(open(old)).get("wall_s_per_run", {}) if os.path.exists(old) else {}
    if args.run:  # keyed by the run's families and tag: the regenerate command's two runs
        walls[args.run] = args.wall_s
    runs = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(OUT, "*_cov*.json")))]
    provenance = dict(runs[0]["provenance"])
    provenance["command"] = args.command
    provenance["models"] = [json.loads(m) for m in sorted(
        {json.dumps(m, sort_keys=True) for d in runs for m in d["provenance"]["models"]})]
    cells = [c for fam, n, steps in found for c in cells_of(fam, n, steps, spread)]
    out = {"command": args.command, "wall_s": sum(walls.values()) if walls else args.wall_s,
           "wall_s_per_run": walls, "cells": cells,
           "shipped_from": ["docs/results/retrain/yardstick_train1_F.json",
                            "docs/results/retrain/spread.json"], "provenance": provenance}
    with open(os.path.join(OUT, "larger.json"), "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
        f.write("\n")
    with open(os.path.join(OUT, "larger.md"), "w") as f:
        f.write(markdown(cells))
    # A variant recorded before whose file this machine no longer holds keeps its record.
    known = os.path.join(OUT, "variants.json")
    kept = json.load(open(known))["variants"] if os.path.exists(known) else {}
    kept.update(variants(os.path.join(ROOT, "datasets", "larger", "models")))
    with open(known, "w") as f:
        json.dump({"about": "Family models trained on more instances (scripts/larger_set.sh), not "
                   "shipped: their files lie in datasets/larger/models/.", "variants": kept},
                  f, indent=1, sort_keys=True)
        f.write("\n")


if __name__ == "__main__":
    main()
