#!/usr/bin/env python3
"""Writes docs/results.md from the JSON files of `obspace evaluate` in docs/results/, next to the
paper's numbers (transcribed from its Tables). Usage: scripts/results_tables.py [--stdout]"""
import json
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RES = os.path.join(ROOT, "docs", "results")
ALPHAS = [0.8, 0.85, 0.9, 0.95, 0.99]

# Paper, per family: few/many sample counts, then per CL: MSE column (value, lo, hi) per method,
# correctness per method, area per method.
PAPER = {
    "motion": {
        "few": 100, "many": 2000, "optimal": 10000,
        "err": {  # method -> rows (value, lo, hi) per CL
            "nn": [(0.32, 78.95, 80.44), (0.25, 84.44, 86.21), (0.23, 89.40, 90.91), (0.49, 95.22, 96.02), (0.98, 99.96, 99.99)],
            "bb_few": [(11.98, 80.28, 99.80), (9.88, 85.39, 99.91), (7.36, 89.60, 99.99), (4.32, 92.60, 100), (1.33, 98.03, 100)],
            "ilp_few": [(2.83, 75.04, 91.87), (2.95, 75.24, 94.01), (2.69, 75.63, 98.43), (2.20, 85.67, 99.88), (1.12, 97.86, 100)],
            "bb_many": [(12.73, 88.66, 96.29), (10.98, 91.93, 98.82), (8.63, 95.93, 99.75), (4.81, 98.59, 100), (0.99, 99.96, 100)],
            "ilp_many": [(2.01, 75.36, 84.46), (2.31, 81.43, 90.18), (1.90, 87.40, 94.16), (2.72, 94.35, 99.06), (0.98, 99.19, 100)],
        },
        "correct": {"nn": [98.7, 99.8, 99.7, 100, 100], "bb_few": [100, 100, 99.8, 99.4, 61],
                    "bb_many": [100] * 5, "ilp_few": [57.7, 52.4, 52.8, 74.8, 59.7],
                    "ilp_many": [79.8, 64.4, 82.3, 98.9, 100], "optimal": [100] * 5},
        "area": {"nn": [1415.07, 1762.30, 2229.01, 3530.87, 4833.31],
                 "bb_few": [2342.52, 2790.63, 3367.96, 4525.46, 5749.98],
                 "bb_many": [2309.52, 2815.55, 3470.37, 4576.97, 6127.58],
                 "ilp_few": [1783.52, 2138.71, 2652.60, 3382.33, 4967.29],
                 "ilp_many": [1514.04, 1902.27, 2365.27, 3374.61, 4820.67],
                 "optimal": [1172.71, 1579.52, 2107.79, 2742.49, 3711.22]},
    },
    "behavior": {
        "few": 300, "many": 6000, "optimal": 30000,
        "err": {
            "nn": [(1.79, 79.54, 84.27), (1.76, 82.34, 88.25), (1.13, 88.31, 91.8), (0.85, 94.14, 97.83), (0.58, 99.18, 99.94)],
            "bb_few": [(11.31, 84.04, 96.41), (9.56, 88.09, 98.02), (7.37, 93.11, 99.40), (4.09, 95.82, 99.95), (0.80, 98.42, 100)],
            "ilp_few": [(2.74, 75.00, 88.70), (2.62, 75.31, 90.94), (1.76, 81.48, 96.56), (1.11, 90.61, 98.80), (0.40, 97.03, 99.95)],
            "bb_many": [(10.47, 85.60, 93.33), (9.45, 90.69, 96.35), (7.44, 95.89, 98.67), (4.22, 97.98, 99.67), (0.91, 99.72, 99.97)],
            "ilp_many": [(2.40, 75.00, 81.90), (3.01, 85.60, 93.33), (1.37, 85.62, 94.55), (0.74, 92.35, 97.50), (0.25, 98.28, 99.61)],
        },
        "correct": {"nn": [93.1, 95.2, 99.8, 95.6, 100], "bb_few": [100, 100, 100, 100, 99.7],
                    "bb_many": [100] * 5, "ilp_few": [10.8, 27.9, 69.2, 68.2, 56.5],
                    "ilp_many": [3.9, 16.2, 55.8, 65.4, 75.8], "optimal": [100] * 5},
        "area": {"nn": [2.75e-3, 3.44e-3, 4.41e-3, 5.69e-3, 9.21e-3],
                 "bb_few": [3.64e-3, 4.41e-3, 7.37e-3, 7.89e-3, 11.19e-3],
                 "bb_many": [3.46e-3, 4.35e-3, 5.81e-3, 7.98e-3, 11.16e-3],
                 "ilp_few": [2.59e-3, 2.99e-3, 3.83e-3, 5.03e-3, 8.01e-3],
                 "ilp_many": [2.39e-3, 2.89e-3, 3.67e-3, 4.87e-3, 7.63e-3],
                 "optimal": [2.15e-3, 2.39e-3, 2.99e-3, 3.95e-3, 6.46e-3]},
    },
    "sensor": {
        "few": 100, "many": 2000, "optimal": 10000,
        "err": {
            "nn": [(0.42, 79.12, 82.05), (0.35, 84.45, 86.63), (0.24, 89.51, 91.01), (0.62, 94.08, 96.29), (0.87, 97.66, 99.94)],
            "bb_few": [(11.04, 87.56, 99.42), (10.18, 91.98, 99.80), (8.20, 93.26, 99.94), (4.20, 94.84, 99.99), (1.87, 97.09, 99.99)],
            "ilp_few": [(3.66, 72.00, 93.54), (3.70, 72.17, 95.76), (4.98, 86.16, 98.78), (3.25, 92.45, 99.73), (0.80, 98.97, 99.99)],
            "bb_many": [(16.26, 93.24, 98.43), (12.10, 95.65, 98.49), (8.12, 96.52, 99.63), (4.28, 98.64, 99.86), (0.93, 99.73, 99.99)],
            "ilp_many": [(4.12, 72.01, 86.43), (3.15, 74.27, 93.60), (4.37, 89.70, 98.32), (3.22, 95.48, 99.53), (0.86, 99.49, 99.98)],
        },
        "correct": {"nn": [99.7, 99.8, 99.8, 98.9, 98.7], "bb_few": [100, 100, 100, 99.9, 95.2],
                    "bb_many": [100] * 5, "ilp_few": [31.4, 67.3, 97.2, 99.1, 99.9],
                    "ilp_many": [14.7, 57.9, 99.8, 100, 100], "optimal": [100] * 5},
        "area": {"nn": [35.22, 41.58, 51.38, 64.53, 99.03],
                 "bb_few": [45.65, 52.16, 63.18, 75.85, 101.49],
                 "bb_many": [46.14, 50.12, 59.10, 71.90, 106.67],
                 "ilp_few": [36.06, 42.42, 53.86, 67.46, 95.28],
                 "ilp_many": [33.95, 40.69, 52.35, 66.08, 96.10],
                 "optimal": [33.01, 34.23, 42.79, 55.01, 73.96]},
    },
}


def load(family, protocol):
    rows, meta = {}, None
    for suffix in ("", "_nn"):
        path = os.path.join(RES, f"{family}_{protocol}{suffix}.json")
        if not os.path.exists(path):
            continue
        data = json.load(open(path))
        if meta is None or suffix == "":
            meta = data if suffix == "" else meta
        for r in data["rows"]:
            rows[(r["method"], r["samples"], round(r["alpha"], 4))] = r
        if suffix == "_nn":
            meta = dict(meta or data)
            meta["nn_wall_s"] = data["wall_s"]
    return rows, meta


def key(method, paper, which):
    n = {"few": paper["few"], "many": paper["many"], "optimal": paper["optimal"]}[which]
    return method, n


def err_cell(r):
    if r is None:
        return "-"
    return f"{r['mae_pp']:.2f} ({100 * r['min_coverage']:.2f}-{100 * r['max_coverage']:.2f})"


def paper_err(v):
    return f"{v[0]:.2f} ({v[1]:.2f}-{v[2]:.2f})"


def section(out, family, protocol):
    rows, meta = load(family, protocol)
    if meta is None:
        return
    p = PAPER[family]
    few, many, opt = p["few"], p["many"], p["optimal"]
    get = lambda m, n, a: rows.get((m, n, round(a, 4)))
    nn_n = 100
    out.append(f"### {family}, {protocol} protocol\n")
    inst = (f"instance seed {meta['instance_seed']}" if protocol == "paper"
            else f"{meta['instances']} instances")
    out.append(f"Measured: 1000 tasks per alpha, {meta['truth']} truth samples per instance, seed "
               f"{meta['seed']}, {inst}, visible samples drawn from a pool of {meta['pool']}. Wall "
               f"time of the classical run {meta['wall_s']:.0f} s (of which sampling "
               f"{meta['sampling_s']:.0f} s)"
               + (f"; of the nn run {meta['nn_wall_s']:.0f} s" if "nn_wall_s" in meta else "") + ".\n")
    if "provenance" not in meta:
        out.append(f"**The classical columns of this section were recorded before 0.3.0 and are not "
                   f"yet regenerated** (`docs/results/{family}_{protocol}.json` has no provenance; "
                   f"it is listed in `scripts/pending_results.json`). The sections of the same kind "
                   f"regenerated on today's code equal their earlier records to 2e-15 (the last "
                   f"bit of mean areas) in every other field.\n")
    out.append(f"Coverage error, mean absolute in pp (range of coverage over tasks in %), few samples:\n")
    out.append(f"| CL | NN ours | NN paper | BB({few}) ours | BB({few}) paper | ILP({few}) ours | ILP({few}) paper | gauss(100) ours |")
    out.append("|---|---|---|---|---|---|---|---|")
    for i, a in enumerate(ALPHAS):
        out.append(f"| {round(100 * a)}% | {err_cell(get('nn', nn_n, a))} | {paper_err(p['err']['nn'][i])} | "
                   f"{err_cell(get('bb', few, a))} | {paper_err(p['err']['bb_few'][i])} | "
                   f"{err_cell(get('ilp', few, a))} | {paper_err(p['err']['ilp_few'][i])} | "
                   f"{err_cell(get('gauss', 100, a))} |")
    out.append(f"\nMany samples:\n")
    out.append(f"| CL | BB({many}) ours | BB({many}) paper | ILP({many}) ours | ILP({many}) paper | optimal({opt}) ours |")
    out.append("|---|---|---|---|---|---|")
    for i, a in enumerate(ALPHAS):
        out.append(f"| {round(100 * a)}% | {err_cell(get('bb', many, a))} | {paper_err(p['err']['bb_many'][i])} | "
                   f"{err_cell(get('ilp', many, a))} | {paper_err(p['err']['ilp_many'][i])} | "
                   f"{err_cell(get('optimal', opt, a))} |")
    cols = [("NN", "nn", nn_n, "nn"), (f"BB({few})", "bb", few, "bb_few"), (f"BB({many})", "bb", many, "bb_many"),
            (f"ILP({few})", "ilp", few, "ilp_few"), (f"ILP({many})", "ilp", many, "ilp_many"),
            (f"optimal({opt})", "optimal", opt, "optimal"), ("gauss(100)", "gauss", 100, None)]
    out.append("\nCorrectness rate, ours / paper (%):\n")
    out.append("| CL | " + " | ".join(c[0] for c in cols) + " |")
    out.append("|---|" + "---|" * len(cols))
    for i, a in enumerate(ALPHAS):
        cells = []
        for _, m, n, pk in cols:
            r = get(m, n, a)
            ours = f"{100 * r['correctness']:.1f}" if r else "-"
            cells.append(f"{ours} / {p['correct'][pk][i]:g}" if pk else ours)
        out.append(f"| {round(100 * a)}% | " + " | ".join(cells) + " |")
    out.append("\nMean area, ours in m^2, and (ours / paper) as a ratio to each one's optimal column:\n")
    out.append("| CL | " + " | ".join(c[0] for c in cols) + " |")
    out.append("|---|" + "---|" * len(cols))
    for i, a in enumerate(ALPHAS):
        ro = get("optimal", opt, a)
        cells = []
        for _, m, n, pk in cols:
            r = get(m, n, a)
            if not r or not ro:
                cells.append("-")
                continue
            ratio = r["mean_area"] / ro["mean_area"]
            pr = f"{p['area'][pk][i] / p['area']['optimal'][i]:.2f}" if pk else "-"
            cells.append(f"{r['mean_area']:.4g} ({ratio:.2f} / {pr})")
        out.append(f"| {round(100 * a)}% | " + " | ".join(cells) + " |")
    out.append("\nMean time per polygon, ms:\n")
    out.append("| CL | " + " | ".join(c[0] for c in cols) + " |")
    out.append("|---|" + "---|" * len(cols))
    for a in ALPHAS:
        cells = []
        for _, m, n, _pk in cols:
            r = get(m, n, a)
            cells.append(f"{r['mean_ms']:.3g}" if r else "-")
        out.append(f"| {round(100 * a)}% | " + " | ".join(cells) + " |")
    out.append(f"\n![{family} {protocol}](img/eval_{family}_{protocol}.png)\n")


def calibrated(out, family):
    path = os.path.join(RES, f"{family}_family_calibrated.json")
    if not os.path.exists(path):
        return
    data = json.load(open(path))
    rows = {(r["method"], round(r["alpha"], 4)): r for r in data["rows"]}
    methods = []
    for r in data["rows"]:
        if r["method"] not in methods:
            methods.append(r["method"])
    out.append(f"### {family}, family protocol, at equal correctness\n")
    out.append(f"Every method with 100 samples, scaled per alpha about each polygon's centroid so that "
               f"{100 * data['calibrate']:.0f}% of 200 calibration tasks per alpha (on "
               f"{data.get('calibration_instances', 20)} instances of their own) "
               f"land above alpha; then the 1000 evaluation tasks per alpha on 50 other instances. "
               f"Wall time {data['wall_s']:.0f} s. Cells: correctness % / coverage error pp / mean area as a ratio "
               f"to gauss's / scale. nn is the shipped family model; this calibration (a quantile "
               f"over tasks clustered in 20 instances) is not a certificate: the certified comparison "
               f"is below and in docs/certificates.md.\n")
    out.append("| CL | " + " | ".join(f"{m}(100)" for m in methods) + " |")
    out.append("|---|" + "---|" * len(methods))
    for a in ALPHAS:
        g = rows.get(("gauss", round(a, 4)))
        cells = []
        for m in methods:
            r = rows.get((m, round(a, 4)))
            ratio = r["mean_area"] / g["mean_area"] if g else float("nan")
            cells.append(f"{100 * r['correctness']:.1f} / {r['mae_pp']:.2f} / {ratio:.3f} / {r['scale']:.3f}")
        out.append(f"| {round(100 * a)}% | " + " | ".join(cells) + " |")
    out.append("")


def nn_paper():
    """The paper models on their own obstacle: correctness, error and area ranges over alphas."""
    print("| family | correctness | mean coverage error | area / BB(few) | area / optimal |")
    print("|---|---|---|---|---|")
    for family in ("motion", "behavior", "sensor"):
        rows, _ = load(family, "paper")
        p = PAPER[family]
        nn = [rows[("nn", 100, round(a, 4))] for a in ALPHAS]
        bb = [rows[("bb", p["few"], round(a, 4))] for a in ALPHAS]
        opt = [rows[("optimal", p["optimal"], round(a, 4))] for a in ALPHAS]
        corr = [r["correctness"] for r in nn]
        err = [r["mae_pp"] for r in nn]
        to_bb = [r["mean_area"] / b["mean_area"] for r, b in zip(nn, bb)]
        to_opt = [r["mean_area"] / o["mean_area"] for r, o in zip(nn, opt)]
        c = (f"{100 * min(corr):.1f}% at every alpha" if min(corr) == max(corr)
             else f"{100 * min(corr):.1f}-{100 * max(corr):.1f}%")
        print(f"| {family} | {c} | {min(err):.2f}-{max(err):.2f} pp | "
              f"{min(to_bb):.2f}-{max(to_bb):.2f} (of BB({p['few']})) | "
              f"{min(to_opt):.2f}-{max(to_opt):.2f} (of optimal({p['optimal']})) |")


def templated(text):
    """The generated blocks and values of a head or tail template (scripts/doc_tables.py)."""
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import doc_tables
    return doc_tables.regenerate("docs/results.md", text)


def main():
    if "--nn-paper" in sys.argv[1:]:
        return nn_paper()
    head = templated(open(os.path.join(RES, "README.head.md")).read())
    out = [head]
    for protocol in ("paper", "family"):
        out.append(f"## {protocol} protocol\n")
        for family in ("motion", "behavior", "sensor"):
            section(out, family, protocol)
            if protocol == "family":
                calibrated(out, family)
    tail = os.path.join(RES, "README.tail.md")
    if os.path.exists(tail):
        out.append(templated(open(tail).read()))
    text = "\n".join(out) + "\n"
    if "--stdout" in sys.argv[1:]:  # scripts/doc_tables.py --check compares it with the file
        sys.stdout.write(text)
    else:
        open(os.path.join(ROOT, "docs", "results.md"), "w").write(text)


if __name__ == "__main__":
    sys.exit(main())
