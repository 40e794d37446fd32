#!/usr/bin/env python3
"""Selection and ensembles (docs/results.md, "Selection and ensembles"), from what
scripts/retrain_tries.sh records in docs/results/retrain/:
- yardstick_trainK_F.json, yardstick_ensemble_F.json: family F's training K (1 shipped) and the
  ensemble of the three, by the ablation's yardstick (certified, evaluation seed 1, 1000 tasks per
  alpha); cell: nn's mean area over the best classical method's
  (docs/results/F_family_certified_conditional.json, the same command);
- F_ensemble_seedS.json: the ensemble with the oracle on evaluation seeds 2 and 3;
- ensemble_bench.json: obspace_bench nnEnsemble/{1,2,3} and generator/bb/100 (medians).
The selected training of a family is the one with the smallest mean yardstick cell over the
alphas; its gap on seeds 2 and 3 is read from docs/results/retrain/spread.json. gap = mean over
tasks of the certified area over the task's oracle area, minus 1 (the mean of the two seeds).
Writes docs/results/retrain/tries.{json,md}.
"""
import argparse
import json
import os
import statistics

from built import built, provenance
from nn_ablation import best_classical, rows

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "docs", "results", "retrain")
FAMILIES = ("behavior", "sensor", "motion")
CANDIDATES = ("train1", "train2", "train3", "ensemble")


def nn_rows(path):
    return {round(r["alpha"], 4): r for r in rows(path) if r["method"] == "nn"}


def yardstick(fam, paths=None):
    """Per candidate (default: CANDIDATES' files here) and alpha: nn's yardstick cell."""
    base = os.path.join(ROOT, "docs", "results", f"{fam}_family_certified_conditional.json")
    best = {round(a, 4): area for a, (_, area) in best_classical(rows(base)).items()}
    paths = paths or {c: os.path.join(OUT, f"yardstick_{c}_{fam}.json") for c in CANDIDATES}
    cells = {}
    for c, path in paths.items():
        got = nn_rows(path)
        cells[c] = {str(a): {"ratio": got[a]["mean_area"] / best[a],
                             "correctness": got[a]["correctness"]} for a in sorted(got)}
    return cells


def ensemble_gaps(fam):
    runs = [nn_rows(os.path.join(OUT, f"{fam}_ensemble_seed{s}.json")) for s in (2, 3)]
    return {str(a): {"gap": statistics.mean(r[a]["oracle_ratio_mean"] - 1.0 for r in runs),
                     "correctness": statistics.mean(r[a]["correctness"] for r in runs)}
            for a in sorted(runs[0])}


def bench(obspace_bin):
    path = os.path.join(OUT, "ensemble_bench.json")
    data = json.load(open(path))
    if "provenance" not in data:  # Google Benchmark's file: add what made it (its motion model)
        data["provenance"] = provenance(
            built(obspace_bin), "build/bin/obspace_bench --benchmark_filter='nnEnsemble|"
            "generator/bb/100$' --benchmark_repetitions=5 --benchmark_report_aggregates_only=true",
            ("motion_family.obsnn",))
        with open(path, "w") as f:
            json.dump(data, f, indent=2)
            f.write("\n")
    med = {b["run_name"]: b["real_time"] for b in data["benchmarks"]
           if b.get("aggregate_name") == "median"}
    bb = med["generator/bb/100"]
    out = {"bb_ms_per_space": bb, "context": data["context"]}
    for k in (1, 2, 3):
        per = med[f"nnEnsemble/{k}"] / 256.0
        out[f"members_{k}"] = {"ms_per_space": per, "bb_over_it": bb / per}
    return out


def families(spread):
    out = []
    for fam in FAMILIES:
        ys = yardstick(fam)
        means = {c: statistics.mean(v["ratio"] for v in ys[c].values()) for c in CANDIDATES}
        selected = min(("train1", "train2", "train3"), key=lambda c: means[c])
        seed = selected[len("train"):]
        ens = ensemble_gaps(fam)
        cells = []
        for a, e in ens.items():
            sp = next(c for c in spread["cells"] if c["family"] == fam and abs(c["alpha"] - float(a)) < 1e-9)
            best = sp["best_classical_gap"]
            g_sel, g_ship = sp["gap_per_training_seed"][seed], sp["gap_per_training_seed"]["1"]
            cells.append({"alpha": float(a), "best_classical_gap": best,
                          "gap_shipped": g_ship, "gap_selected": g_sel,
                          "gap_ensemble": e["gap"], "correctness_ensemble": e["correctness"],
                          "selected_over_best": g_sel / best, "ensemble_over_best": e["gap"] / best})
        out.append({"family": fam, "yardstick": ys, "yardstick_mean": means, "selected": selected,
                    "cells": cells})
    return out


def markdown(fams, speed):
    lines = ["| family | alpha | yardstick: training 1 / 2 / 3 / ensemble | selected | "
             "gap: shipped | gap: selected | gap: ensemble | best classical's gap | "
             "selected / best | ensemble / best | ensemble's correctness |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for f in fams:
        for c in f["cells"]:
            a = str(c["alpha"])
            ys = " / ".join(f"{f['yardstick'][k][a]['ratio']:.3f}" for k in CANDIDATES)
            lines.append(f"| {f['family']} | {c['alpha']:.2f} | {ys} | {f['selected']} | "
                         f"{c['gap_shipped']:.3f} | {c['gap_selected']:.3f} | "
                         f"{c['gap_ensemble']:.3f} | {c['best_classical_gap']:.3f} | "
                         f"{c['selected_over_best']:.3f} | {c['ensemble_over_best']:.3f} | "
                         f"{c['correctness_ensemble']:.3f} |")
    lines += ["", "| members | ms per space (batch 256, 2 threads) | bb's time over it |",
              "|---|---|---|"]
    for k in (1, 2, 3):
        m = speed[f"members_{k}"]
        lines.append(f"| {k} | {m['ms_per_space']:.3f} | {m['bb_over_it']:.1f}x |")
    lines.append(f"| bb (100 samples) | {speed['bb_ms_per_space']:.3f} | 1.0x |")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--wall-s", type=float, default=None)
    ap.add_argument("--command", default="scripts/retrain_tries.sh")
    ap.add_argument("--bin", default=os.environ.get("OBSPACE_BIN", "build/bin/obspace"))
    args = ap.parse_args()
    spread = json.load(open(os.path.join(OUT, "spread.json")))
    runs = [json.load(open(os.path.join(OUT, n))) for n in sorted(os.listdir(OUT))
            if n.startswith("yardstick_") or "_ensemble_seed" in n]
    revisions = {d["provenance"]["revision"] for d in runs}
    if len(revisions) != 1:
        raise SystemExit(f"retrain_tries: the runs come from several revisions: {sorted(revisions)}")
    provenance = dict(runs[0]["provenance"])
    provenance["command"] = args.command
    provenance["models"] = [json.loads(m) for m in sorted(
        {json.dumps(m, sort_keys=True) for d in runs for m in d["provenance"]["models"]})]
    fams, speed = families(spread), bench(args.bin)
    out = {"command": args.command, "wall_s": args.wall_s, "families": fams, "speed": speed,
           "gaps_of_trainings_from": "docs/results/retrain/spread.json",
           "provenance": provenance}
    with open(os.path.join(OUT, "tries.json"), "w") as f:
        json.dump(out, f, indent=1, sort_keys=True)
        f.write("\n")
    with open(os.path.join(OUT, "tries.md"), "w") as f:
        f.write(markdown(fams, speed))


if __name__ == "__main__":
    main()
