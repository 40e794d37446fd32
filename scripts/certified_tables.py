#!/usr/bin/env python3
"""Markdown tables of docs/results/<family>_family_certified[_conditional].json (docs/certificates.md).

Per method and alpha: certified scale, measured correctness with its Wilson and instance-clustered
95% intervals, mean area, and the area over the best single-part method's (gauss, hotelling, ilp,
bb, nn) at the same alpha.
Usage: scripts/certified_tables.py docs/results/behavior_family_certified_conditional.json ...
"""
import json
import sys

SINGLE = {"gauss", "hotelling", "ilp", "bb", "nn"}


def table(path):
    rows = json.load(open(path))["rows"]
    best = {}
    for r in rows:
        if r["method"] in SINGLE:
            best[r["alpha"]] = min(best.get(r["alpha"], float("inf")), r["mean_area"])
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


if __name__ == "__main__":
    print("\n\n".join(table(p) for p in sys.argv[1:]))
