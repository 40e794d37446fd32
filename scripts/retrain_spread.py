#!/usr/bin/env python3
"""The retraining spread (docs/results.md, "The retraining spread"), from the evaluations that
scripts/retrain_spread.sh records (docs/results/retrain/F_trainK_seedS.json: family F's nn model of
training seed K, 1 the shipped one, evaluated on evaluation seed S with the oracle).

Per family and alpha: gap(nn) = mean over tasks of nn's certified area over the task's oracle area,
minus 1, for each training seed (the mean over the evaluation seeds), the mean over training seeds
and their spread (largest minus smallest); gap(nn) over the best single-part classical method's
gap (docs/results/oracle/gap.json, the same evaluation seeds) for the mean and for the worst
training seed. Writes docs/results/retrain/spread.{json,md} and the retrained models' identities in
docs/results/retrain/variants.json (their files lie in datasets/retrain/models/, not shipped).
"""
import argparse
import glob
import json
import os
import re
import statistics

from check_recorded import fnv1a64  # the checksum check_recorded.py compares

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "docs", "results", "retrain")


def load_runs():
    runs = {}  # (family, train seed, eval seed) -> json
    for path in sorted(glob.glob(os.path.join(OUT, "*_train*_seed*.json"))):
        m = re.match(r"(\w+)_train(\d+)_seed(\d+)\.json$", os.path.basename(path))
        if m:
            runs[(m.group(1), int(m.group(2)), int(m.group(3)))] = json.load(open(path))
    if not runs:
        raise SystemExit(f"retrain_spread: no F_trainK_seedS.json in {OUT}")
    return runs


def variants(folder=os.path.join(ROOT, "datasets", "retrain", "models")):
    """The identities of the models in folder (what a docs/results/D/variants.json lists)."""
    out = {}
    for model in sorted(glob.glob(os.path.join(folder, "*.obsnn"))):
        manifest = json.load(open(model + ".json"))
        name = os.path.basename(model)[:-len(".obsnn")]
        out[name] = {"file": os.path.relpath(model, ROOT), "family": manifest["family"],
                     "model_fnv1a64": fnv1a64(model), "train_command": manifest["train_command"],
                     "dataset_command": manifest["dataset_command"], "seed": manifest["seed"],
                     "train_s": manifest["train_s"]}
    return out


def cells_of(runs, best):
    cells = []
    for fam in ("behavior", "sensor", "motion"):
        keys = [k for k in runs if k[0] == fam]
        if not keys:
            continue
        trains = sorted({k[1] for k in keys})
        evals = sorted({k[2] for k in keys})
        alphas = sorted({r["alpha"] for k in keys for r in runs[k]["rows"]})
        for alpha in alphas:
            per_train, correct = {}, {}
            for t in trains:
                rows = [next(r for r in runs[(fam, t, s)]["rows"]
                             if r["alpha"] == alpha and r["method"] == "nn") for s in evals]
                per_train[t] = statistics.mean(r["oracle_ratio_mean"] - 1.0 for r in rows)
                correct[t] = statistics.mean(r["correctness"] for r in rows)
            gaps = list(per_train.values())
            g_best = best.get((fam, alpha))
            cells.append({
                "family": fam, "alpha": alpha, "training_seeds": trains, "evaluation_seeds": evals,
                "gap_per_training_seed": {str(t): g for t, g in per_train.items()},
                "correctness_per_training_seed": {str(t): c for t, c in correct.items()},
                "gap_mean": statistics.mean(gaps), "spread": max(gaps) - min(gaps),
                "best_classical_gap": g_best,
                "mean_over_best_classical": statistics.mean(gaps) / g_best if g_best else None,
                "worst_over_best_classical": max(gaps) / g_best if g_best else None})
    return cells


def markdown(cells):
    seeds = cells[0]["training_seeds"]
    lines = ["| family | alpha | " + " | ".join(f"gap(nn), training seed {t}" for t in seeds) +
             " | mean | spread | best classical's gap | mean / best | worst / best |",
             "|---|---|" + "---|" * (len(seeds) + 5)]
    for c in cells:
        per = " | ".join(f"{c['gap_per_training_seed'][str(t)]:.3f}" for t in seeds)
        ratio = lambda x: "-" if x is None else f"{x:.3f}"
        lines.append(f"| {c['family']} | {c['alpha']:.2f} | {per} | {c['gap_mean']:.3f} | "
                     f"{c['spread']:.3f} | {ratio(c['best_classical_gap'])} | "
                     f"{ratio(c['mean_over_best_classical'])} | "
                     f"{ratio(c['worst_over_best_classical'])} |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wall-s", type=float, default=None)
    ap.add_argument("--command", default="scripts/retrain_spread.sh")
    args = ap.parse_args()
    runs = load_runs()
    gap = json.load(open(os.path.join(ROOT, "docs", "results", "oracle", "gap.json")))
    best = {(c["family"], c["alpha"]): c["methods"][c["best_classical"]]["gap"]
            for c in gap["cells"]}
    revisions = {d["provenance"]["revision"] for d in runs.values()}
    if len(revisions) != 1:
        raise SystemExit(f"retrain_spread: the runs come from several revisions: {sorted(revisions)}")
    provenance = dict(runs[sorted(runs)[0]]["provenance"])
    provenance["command"] = args.command
    provenance["models"] = sorted({json.dumps(m, sort_keys=True) for d in runs.values()
                                   for m in d["provenance"]["models"]})
    provenance["models"] = [json.loads(m) for m in provenance["models"]]
    cells = cells_of(runs, best)
    out = {"command": args.command, "wall_s": args.wall_s, "cells": cells,
           "best_classical_from": "docs/results/oracle/gap.json", "provenance": provenance}
    with open(os.path.join(OUT, "spread.json"), "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
        f.write("\n")
    with open(os.path.join(OUT, "spread.md"), "w") as f:
        f.write(markdown(cells))
    with open(os.path.join(OUT, "variants.json"), "w") as f:
        json.dump({"about": "Retrained family models (scripts/retrain_spread.sh), not shipped: "
                   "their files lie in datasets/retrain/models/.", "variants": variants()},
                  f, indent=1, sort_keys=True)
        f.write("\n")


if __name__ == "__main__":
    main()
