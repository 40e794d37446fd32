#!/usr/bin/env python3
"""nn's certified mean area over the best of the classical single-part methods, per alpha.

Usage: nn_ablation.py BASELINE.json NN.json [NN2.json ...]
BASELINE.json: an `obspace evaluate --certify` run with gauss, ilp, bb, tolerance (and nn);
NN.json: the same command (same seed, tasks, truth, calibration instances) with nn:100 only.
Prints, per file and alpha: correctness / mean area / area over the best classical method.
"""
import json
import sys

CLASSICAL = ("gauss", "ilp", "bb", "tolerance")


def rows(path):
    return json.load(open(path))["rows"]


def best_classical(base):
    best = {}
    for r in base:
        if r["method"] in CLASSICAL:
            a = r["alpha"]
            if a not in best or r["mean_area"] < best[a][1]:
                best[a] = (r["method"], r["mean_area"])
    return best


def main():
    base = rows(sys.argv[1])
    best = best_classical(base)
    print("best classical:", {a: f"{m} {v:.4g}" for a, (m, v) in sorted(best.items())})
    for path in sys.argv[2:]:
        cells = []
        for r in rows(path):
            if r["method"] != "nn":
                continue
            m, v = best[r["alpha"]]
            cells.append(f"{r['alpha']:.2f}: {100 * r['correctness']:.1f}% / {r['mean_area']:.4g} / "
                         f"{r['mean_area'] / v:.3f}x {m}")
        print(path, " | ".join(cells))


if __name__ == "__main__":
    main()
