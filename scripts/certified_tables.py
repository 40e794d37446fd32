#!/usr/bin/env python3
"""Markdown tables of docs/results/<family>_family_certified[_conditional].json (docs/certificates.md).

Per method and alpha: certified scale, measured correctness with its Wilson and instance-clustered
95% intervals, mean area, and the area over the best single-part method's (gauss, hotelling, ilp,
bb, nn) at the same alpha. In the summary, bold: measured correctness below 1 - delta; "!": the
row's instance-clustered 95% interval stays below 1 - delta (inconsistent with the guarantee).
Usage: scripts/certified_tables.py docs/results/behavior_family_certified_conditional.json ...
       scripts/certified_tables.py --summary [_conditional]   (the compact tables of certificates.md:
       correctness / area over the best single-part method's, families behavior, sensor, motion)
       scripts/certified_tables.py --shortfalls [_conditional] (the rows below 1 - delta, as a list)
       scripts/certified_tables.py --areas                    (nn, multi and multi-nn against the
       best classical and the best single-part method, conditional rule)
       scripts/certified_tables.py --targets                  (nn's area target, <= 0.90x the
       best classical method's, and correctness >= 95%, per family: met or missed by how much)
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


FAMILIES = ("behavior", "sensor", "motion")
CLASSICAL = ("gauss", "hotelling", "ilp", "bb", "tolerance")


def load(family, suffix):
    return json.load(open(f"docs/results/{family}_family_certified{suffix}.json"))["rows"]


def shortfalls(suffix):
    n, out, flagged = 0, [], 0
    for family in FAMILIES:
        for r in load(family, suffix):
            n += 1
            target = 1.0 - r.get("delta", 0.05)
            flagged += not r.get("consistent", True)
            if r["correctness"] < target:
                c = r["correctness_ci95_instances"]
                out.append(f"- {r['method']}:{r['samples']} on {family} at {r['alpha']:.2f}: "
                           f"{100 * r['correctness']:.1f}% (by instance, 95% interval "
                           f"[{100 * c[0]:.1f}, {100 * c[1]:.1f}])"
                           + ("; **inconsistent with the guarantee**"
                              if not r.get("consistent", True) else "; consistent with it"))
    head = (f"{n - len(out)} of {n} rows measured a correctness of at least 95%; "
            f"{flagged} {'row is' if flagged == 1 else 'rows are'} inconsistent with the guarantee "
            f"(interval below 95%)" + (":" if out else "."))
    print("\n".join([head] + out))


def by_method_alpha(rows):
    """Rows keyed by (method, alpha), and the sorted alphas."""
    return ({(r["method"], round(r["alpha"], 4)): r for r in rows},
            sorted({round(r["alpha"], 4) for r in rows}))


def least_area(by, methods, a):
    """(mean area, method) of the smallest of methods at alpha a."""
    return min((by[(m, a)]["mean_area"], m) for m in methods if (m, a) in by)


def areas():
    print("| family | alpha | best classical | nn / best classical | best single-part | "
          "multi / best single | multi-nn / best single |")
    print("|---|---|---|---|---|---|---|")
    for family in FAMILIES:
        by, alphas = by_method_alpha(load(family, "_conditional"))
        for a in alphas:
            classical, single = least_area(by, CLASSICAL, a), least_area(by, SINGLE, a)
            print(f"| {family} | {a:.2f} | {classical[1]} | "
                  f"{by[('nn', a)]['mean_area'] / classical[0]:.3f} | {single[1]} | "
                  f"{by[('multi', a)]['mean_area'] / single[0]:.3f} | "
                  f"{by[('multi-nn', a)]['mean_area'] / single[0]:.3f} |")


def targets(limit=0.90):
    print("| family | best classical (per alpha) | nn / best classical, 0.80 / 0.90 / 0.95 | "
          f"area <= {limit:.2f}x | nn correctness | >= 95% |")
    print("|---|---|---|---|---|---|")
    for family in FAMILIES:
        by, alphas = by_method_alpha(load(family, "_conditional"))
        ratio, best, correct = [], [], []
        for a in alphas:
            classical = least_area(by, CLASSICAL, a)
            ratio.append(by[("nn", a)]["mean_area"] / classical[0])
            best.append(classical[1])
            correct.append(by[("nn", a)]["correctness"])
        missed = [(a, r) for a, r in zip(alphas, ratio) if r > limit + 5e-4]
        area = ("yes" if not missed else "**no**: by " + ", ".join(
            f"{100 * (r - limit):.1f} points at {a:.2f}" for a, r in missed))
        names = "/".join(dict.fromkeys(best))
        print(f"| {family} | {names} | {' / '.join(f'{r:.3f}' for r in ratio)} | {area} | "
              f"{' / '.join(f'{100 * c:.1f}' for c in correct)}% | "
              f"{'yes' if min(correct) >= 0.95 else '**no**'} |")


if __name__ == "__main__":
    if sys.argv[1:2] == ["--targets"]:
        sys.exit(targets())
    if sys.argv[1:2] == ["--shortfalls"]:
        sys.exit(shortfalls(sys.argv[2] if len(sys.argv) > 2 else ""))
    if sys.argv[1:2] == ["--areas"]:
        sys.exit(areas())
    if sys.argv[1:2] == ["--summary"]:
        print(summary(sys.argv[2] if len(sys.argv) > 2 else ""))
    else:
        print("\n\n".join(table(p) for p in sys.argv[1:]))
