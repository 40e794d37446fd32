#!/usr/bin/env python3
"""The ablation table of docs/learning.md from docs/results/ablation/*.json.

Each file is `obspace evaluate --family F --protocol family --methods nn:100 --alphas 0.8,0.9,0.95
--certify 0.05 --certify-confidence 0.05 --calibration-instances 100 --tasks 1000 --truth 20000
--seed 1` of one trained model; a0_paper_recipe_F.json is the full recorded run of issue 10 (all
methods), whose gauss, ilp, bb and tolerance rows are the yardstick. Cells: nn's mean area at
certified correctness over the best of those four at that alpha; in bold where nn's measured
correctness on the 1000 test tasks is below 95%.
"""
import os
import sys

from nn_ablation import best_classical, rows

HERE = os.path.join(os.path.dirname(__file__), "..", "docs", "results", "ablation")
FAMILIES = ("motion", "sensor", "behavior")
ALPHAS = (0.8, 0.9, 0.95)
ROWS = (
    ("a0_paper_recipe", "paper recipe (issue 4's shipped family models): min-max per set, 4 vertices, multi-label MSE; d_model 64, 2 layers; 200 instances; 3000 x 64", "235-325 s, 2 threads"),
    ("a1_whiten_quad_mse", "whitened input (principal axes, third-moment signs), 4 vertices, multi-label MSE; small net; 200 instances; 2000 x 64", "42-50 s"),
    ("a2_gauss_prior", "untrained whitened support network (= a Gaussian region, circumscribed 16-gon)", "0 steps"),
    ("a3_whiten_support_coverage", "whitened, support output (K 16), coverage loss (gauge about the predicted centre); 200 instances; 3000 x 64", "86 s, 2 threads"),
    ("a4_scale_inputs", "a3 + the set's standard deviations as inputs (whiten-scale); 2000 x 64", "69 s"),
    ("a5_1000_instances", "a4 on 1,000 instances (no labels needed)", "67-91 s"),
    ("a6_centroid_gauge_longer", "a5 + needed scale about the polygon's centroid (as certificates scale) + 4000 x 128", "354-362 s"),
    ("final", "shipped: a6 + sample counts 30-200 per step (count an input); 2 threads, alone", "273-308 s"),
)


def best(family):
    b = best_classical(rows(os.path.join(HERE, f"a0_paper_recipe_{family}.json")))
    return {round(a, 4): area for a, (_, area) in b.items()}


def main():
    bests = {f: best(f) for f in FAMILIES}
    head = "| row | what changed | training | " + " | ".join(
        f"{f} {a:.2f}" for f in FAMILIES for a in ALPHAS) + " |"
    print(head)
    print("|" + "---|" * (3 + len(FAMILIES) * len(ALPHAS)))
    for name, what, train in ROWS:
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
                cells.append(f"**{cell}** ({100 * r['correctness']:.1f}%)" if r["correctness"] < 0.95 else cell)
        print(f"| {name} | {what} | {train} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    sys.exit(main())
