#!/usr/bin/env python3
"""The ablation tables of docs/learning.md from docs/results/ablation/*.json (scripts/ablation.sh).

Each row file is `obspace evaluate --family F --protocol family --methods nn:100 --alphas
0.8,0.9,0.95 --certify 0.05 --tasks 1000 --truth 20000 --seed 1 --nn-model VARIANT` (the
training-conditional rule, K = 100); the yardstick is the gauss, ilp, bb and tolerance rows of
docs/results/F_family_certified_conditional.json, made by the same command. Cells: nn's mean area
at certified correctness over the best of those four at that alpha; in bold, with the measured
correctness, where it is below 95%. Training times are the variants' own (variants.json).

Usage: ablation_table.py            the ablation table
       ablation_table.py --cross    each family model on every family at alpha 0.90
"""
import json
import os
import sys

from nn_ablation import best_classical, rows

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
HERE = os.path.join(ROOT, "docs", "results", "ablation")
FAMILIES = ("motion", "sensor", "behavior")
ALPHAS = (0.8, 0.9, 0.95)
ROWS = (
    ("a0_paper_recipe", "the paper's recipe: min-max per set, 4 vertices, multi-label MSE; d_model 64, 2 layers; 200 instances; 3000 x 64"),
    ("a1_whiten_quad_mse", "whitened input (principal axes, third-moment signs), 4 vertices, multi-label MSE; small net; 200 instances; 2000 x 64"),
    ("a2_gauss_prior", "the untrained whitened support network (a Gaussian region, circumscribed 16-gon), calibrated"),
    ("a3_whiten_support_coverage", "whitened, support output (K 16), coverage loss; small net; 200 instances; 3000 x 64"),
    ("a3b_paper_size_net_600_steps", "a3 with the paper-size network (d_model 64, 2 layers), 600 x 64"),
    ("a4_scale_inputs", "a3 + the set's standard deviations as inputs (whiten-scale); 2000 x 64"),
    ("a5_1000_instances", "a4 on 1,000 instances (no labels needed)"),
    ("a6_longer", "a5 trained 4000 x 128"),
    ("final", "shipped family model: a6 + sample counts 30-200 per step (the count an input)"),
)


def yardstick(family):
    path = os.path.join(ROOT, "docs", "results", f"{family}_family_certified_conditional.json")
    return {round(a, 4): area for a, (_, area) in best_classical(rows(path)).items()}


def training(name, variants, manifests):
    times = [v["train_s"] for v in variants.values() if v["row"] == name]
    if name == "final":
        times = [m["train_s"] for m in manifests]
    if not times:
        return "-"
    lo, hi = min(times), max(times)
    return f"{lo:.0f} s" if round(lo) == round(hi) else f"{lo:.0f}-{hi:.0f} s"


def table():
    variants = json.load(open(os.path.join(HERE, "variants.json")))["variants"]
    manifests = [json.load(open(os.path.join(ROOT, "scenarios", "models", f"{f}_family.obsnn.json")))
                 for f in FAMILIES]
    bests = {f: yardstick(f) for f in FAMILIES}
    print("| row | what | training | " +
          " | ".join(f"{f} {a:.2f}" for f in FAMILIES for a in ALPHAS) + " |")
    print("|" + "---|" * (3 + len(FAMILIES) * len(ALPHAS)))
    for name, what in ROWS:
        cells = []
        for f in FAMILIES:
            path = os.path.join(HERE, f"{name}_{f}.json")
            if not os.path.exists(path):
                cells += ["-"] * len(ALPHAS)
                continue
            got = {round(r["alpha"], 4): r for r in rows(path) if r["method"] == "nn"}
            for a in ALPHAS:
                r = got[round(a, 4)]
                cell = f"{r['mean_area'] / bests[f][round(a, 4)]:.3f}"
                cells.append(f"**{cell}** ({100 * r['correctness']:.1f}%)"
                             if r["correctness"] < 0.95 else cell)
        print(f"| {name} | {what} | {training(name, variants, manifests)} | " +
              " | ".join(cells) + " |")


def cross():
    print("| model \\ obstacles | " + " | ".join(FAMILIES) + " |")
    print("|---|" + "---|" * len(FAMILIES))
    own = {}
    for f in FAMILIES:
        r = [r for r in rows(os.path.join(HERE, f"final_{f}.json"))
             if r["method"] == "nn" and round(r["alpha"], 4) == 0.9][0]
        own[f] = r["mean_area"]
    for m in FAMILIES:
        cells = []
        for f in FAMILIES:
            name = f"final_{f}.json" if m == f else f"cross_{m}_on_{f}.json"
            r = [r for r in rows(os.path.join(HERE, name))
                 if r["method"] == "nn" and round(r["alpha"], 4) == 0.9][0]
            best = yardstick(f)[0.9]
            cells.append(f"{r['mean_area'] / best:.3f} / {r['mean_area'] / own[f]:.2f} / "
                         f"{100 * r['correctness']:.1f}% / {r['scale']:.2f}")
        print(f"| {m}_family | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    cross() if "--cross" in sys.argv[1:] else table()
