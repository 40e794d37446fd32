#!/usr/bin/env python3
"""The gap to the oracle (docs/results.md, "The oracle and the gap"), from the certified
evaluations with oracle references that scripts/oracle_gap.sh records (DIR/F_seedS.json).

gap(m) = mean over tasks of (m's certified area / the task's oracle area) - 1: single-part
methods against the single-part oracle, multi-part ones (multi, multi-nn) against the multi-part
oracle. Per family and alpha: each method's gap per seed, their mean and spread (largest minus
smallest), the best single-part classical method (gauss, ilp, bb, tolerance), the ratio
gap(nn) / gap(best classical), and the Gaussian reference (a certified Gaussian ellipse from the
same sample count, over the true ellipse, minus 1: what estimation noise alone costs an exactly
Gaussian obstacle). Writes DIR/gap.json and DIR/gap.md.
"""
import argparse
import glob
import json
import os
import re
import statistics

CLASSICAL = ["gauss", "ilp", "bb", "tolerance"]
MULTI = ["multi", "multi-nn"]
METHODS = CLASSICAL + ["nn"] + MULTI


def gap_of(row):
    key = "multi_oracle_ratio_mean" if row["method"] in MULTI else "oracle_ratio_mean"
    return row[key] - 1.0


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--wall-s", type=float, default=None)
    ap.add_argument("--command", default="scripts/oracle_gap.sh")
    args = ap.parse_args()
    runs = {}  # (family, seed) -> json
    for path in sorted(glob.glob(os.path.join(args.dir, "*_seed*.json"))):
        m = re.match(r"(\w+)_seed(\d+)\.json$", os.path.basename(path))
        if not m:
            continue
        with open(path) as f:
            runs[(m.group(1), int(m.group(2)))] = json.load(f)
    if not runs:
        raise SystemExit(f"oracle_gap: no F_seedS.json in {args.dir}")
    families = [f for f in ("behavior", "sensor", "motion") if any(k[0] == f for k in runs)]
    seeds = sorted({k[1] for k in runs})
    cells = []
    for fam in families:
        alphas = sorted({r["alpha"] for (f, _), d in runs.items() if f == fam for r in d["rows"]})
        for alpha in alphas:
            cell = {"family": fam, "alpha": alpha, "seeds": [], "methods": {}}
            per = {m: [] for m in METHODS}
            area = {m: [] for m in METHODS}
            correct = {m: [] for m in METHODS}
            refs, oracle_area, multi_oracle_area = [], [], []
            for seed in seeds:
                d = runs.get((fam, seed))
                if d is None:
                    continue
                cell["seeds"].append(seed)
                rows = {r["method"]: r for r in d["rows"] if r["alpha"] == alpha}
                for m in METHODS:
                    if m in rows:
                        per[m].append(gap_of(rows[m]))
                        area[m].append(rows[m]["mean_area"])
                        correct[m].append(rows[m]["correctness"])
                oracle_area.append(rows["oracle"]["mean_area"])
                multi_oracle_area.append(rows["multi-oracle"]["mean_area"])
                for g in d.get("gaussian_references", []):
                    if g["alpha"] == alpha and g["samples"] == 100:
                        refs.append(g["certified_over_ellipse"] - 1.0)
            for m in METHODS:
                if per[m]:
                    cell["methods"][m] = {
                        "gap": statistics.mean(per[m]),
                        "gap_per_seed": per[m],
                        "spread": max(per[m]) - min(per[m]),
                        "mean_area": statistics.mean(area[m]),
                        "correctness": statistics.mean(correct[m]),
                    }
            cell["oracle_mean_area"] = statistics.mean(oracle_area)
            cell["multi_oracle_mean_area"] = statistics.mean(multi_oracle_area)
            cell["gaussian_reference_gap"] = statistics.mean(refs) if refs else None
            best = min((m for m in CLASSICAL if m in cell["methods"]),
                       key=lambda m: cell["methods"][m]["gap"])
            cell["best_classical"] = best
            g_best = cell["methods"][best]["gap"]
            g_nn = cell["methods"]["nn"]["gap"]
            cell["nn_over_best_classical"] = g_nn / g_best if g_best > 0 else None
            cell["nn_over_gauss"] = (g_nn / cell["methods"]["gauss"]["gap"]
                                     if cell["methods"]["gauss"]["gap"] > 0 else None)
            for m in MULTI:
                if m in cell["methods"]:
                    cell[f"{m}_over_best_classical"] = (cell["methods"][m]["gap"] / g_best
                                                        if g_best > 0 else None)
                    cell[f"{m}_area_over_nn"] = (cell["methods"][m]["mean_area"] /
                                                 cell["methods"]["nn"]["mean_area"])
            cells.append(cell)

    checks = []

    def check(name, fam, value, limit, note=""):
        ok = value is not None and value <= limit
        checks.append({"target": name, "family": fam, "value": value, "limit": limit,
                       "met": ok, "note": note})

    for c in cells:
        fam, a = c["family"], c["alpha"]
        if fam in ("behavior", "sensor"):
            check(f"gap(nn) <= 0.5 gap(best classical) at {a:.2f}", fam,
                  c["nn_over_best_classical"], 0.5)
        if fam == "motion":
            check(f"gap(nn) <= 0.75 gap(gauss) at {a:.2f}", fam, c["nn_over_gauss"], 0.75,
                  "or what remains is statistical: compare gap(nn) with the Gaussian reference")
        if fam == "behavior":
            for m in MULTI:
                check(f"gap({m}, multi-part oracle) <= 0.5 gap(best classical) at {a:.2f}", fam,
                      c.get(f"{m}_over_best_classical"), 0.5)
        if fam in ("sensor", "motion"):
            for m in MULTI:
                check(f"{m}'s mean area <= nn's at {a:.2f}", fam, c.get(f"{m}_area_over_nn"), 1.0)

    # The runs' provenance (one revision, the same models), as made by the script.
    provenance = dict(runs[sorted(runs)[0]]["provenance"])
    provenance["command"] = args.command
    revisions = {d["provenance"]["revision"] for d in runs.values()}
    if len(revisions) != 1:
        raise SystemExit(f"oracle_gap: the runs come from several revisions: {sorted(revisions)}")
    out = {"command": args.command, "seeds": seeds, "wall_s": args.wall_s, "cells": cells,
           "checks": checks, "provenance": provenance}
    with open(os.path.join(args.dir, "gap.json"), "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
        f.write("\n")

    def fmt(x, d=3):
        return "-" if x is None else f"{x:.{d}f}"

    lines = ["| family | alpha | " + " | ".join(METHODS) +
             " | best classical | gap(nn) / best | Gaussian reference |",
             "|---|---|" + "---|" * (len(METHODS) + 3)]
    for c in cells:
        vals = []
        for m in METHODS:
            e = c["methods"].get(m)
            vals.append("-" if e is None else f"{e['gap']:.3f} (±{e['spread'] / 2:.3f})")
        lines.append(f"| {c['family']} | {c['alpha']:.2f} | " + " | ".join(vals) +
                     f" | {c['best_classical']} | {fmt(c['nn_over_best_classical'])} | "
                     f"{fmt(c['gaussian_reference_gap'])} |")
    lines.append("")
    lines.append("| target | family | measured | limit | |")
    lines.append("|---|---|---|---|---|")
    for k in checks:
        if k["value"] is None:
            verdict = "not measurable"
        elif k["met"]:
            verdict = "met"
        else:
            verdict = f"missed by {k['value'] - k['limit']:.3f}"
        lines.append(f"| {k['target']} | {k['family']} | {fmt(k['value'])} | {k['limit']} | "
                     f"{verdict} |")
    with open(os.path.join(args.dir, "gap.md"), "w") as f:
        f.write("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
