#!/usr/bin/env python3
"""Markdown tables of docs/results/<family>_family_certified[_conditional].json (docs/certificates.md).

Per method and alpha: certified scale, measured correctness with its Wilson and instance-clustered
95% intervals, mean area, and the area over the best single-part method's (gauss, hotelling, ilp,
bb, nn) at the same alpha. In the summary, bold: measured correctness below 1 - delta; "!": the
row's instance-clustered 95% interval stays below 1 - delta (inconsistent with the guarantee).
Usage: scripts/certified_tables.py docs/results/behavior_family_certified_conditional.json ...
       scripts/certified_tables.py --summary [_conditional]   (the compact tables of certificates.md:
       correctness / area over the best single-part method's, families behavior, sensor, motion)
"""
import json
import os
import sys

os.chdir(os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

SINGLE = {"gauss", "hotelling", "ilp", "bb", "nn"}


def best_single(rows):
    """Per alpha, the least mean area of a single-part method."""
    best = {}
    for r in rows:
        if r["method"] in SINGLE:
            best[r["alpha"]] = min(best.get(r["alpha"], float("inf")), r["mean_area"])
    return best


def table(path):
    rows = json.load(open(path))["rows"]
    best = best_single(rows)
    out = [f"`{path}`", "",
           "| method | alpha | scale | correctness | Wilson 95% | by instance 95% | mean area [m^2] | / best single |",
           "|---|---|---|---|---|---|---|---|"]
    for r in rows:
        w = r.get("correctness_ci95", [0, 0])
        c = r.get("correctness_ci95_instances")
        out.append(
            f"| {r['method']}:{r['samples']} | {r['alpha']:.2f} | {r['scale']:.3f} | "
            f"{100 * r['correctness']:.1f}% | [{100 * w[0]:.1f}, {100 * w[1]:.1f}] | "
            f"{f'[{100 * c[0]:.1f}, {100 * c[1]:.1f}]' if c else '-'} | {r['mean_area']:.4g} | "
            f"{r['mean_area'] / best[r['alpha']]:.3f} |")
    return "\n".join(out)


def summary(suffix):
    cols, cells, methods = [], {}, []
    for family in ("behavior", "sensor", "motion"):
        rows = json.load(open(f"docs/results/{family}_family_certified{suffix}.json"))["rows"]
        best = best_single(rows)
        for a in sorted(best):
            cols.append((family, a))
        for r in rows:
            m = f"{r['method']}:{r['samples']}"
            if m not in methods:
                methods.append(m)
            c = f"{100 * r['correctness']:.1f}%"
            if r["correctness"] < 1.0 - r.get("delta", 0.05):
                c = f"**{c}**"
            if not r.get("consistent", True):
                c += " !"
            cells[(m, family, r["alpha"])] = f"{c} / {r['mean_area'] / best[r['alpha']]:.2f}"
    out = ["| method | " + " | ".join(f"{f} {a:.2f}" for f, a in cols) + " |",
           "|---|" + "---|" * len(cols)]
    for m in methods:
        out.append(f"| {m} | " + " | ".join(cells.get((m, f, a), "-") for f, a in cols) + " |")
    return "\n".join(out)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--summary"]:
        print(summary(sys.argv[2] if len(sys.argv) > 2 else ""))
    else:
        print("\n\n".join(table(p) for p in sys.argv[1:]))
