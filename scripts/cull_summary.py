#!/usr/bin/env python3
"""Compares plans of the same scenes with and without a `spaces` option: culling by the reachable
region (scripts/cull_scenes.sh) or batched nn spaces (scripts/batch_spaces.sh); docs/scale.md,
"Spaces at scale".

Reads every DIR/<scene>.json with its DIR/<scene>_<variant>.json (--variant, default cull) and
writes DIR/summary.json and DIR/summary.md: per scene and method the slices, the share culled, the
spaces' build time of both, the mean space's relative change, the planning time, whether the runs
are the same (solved runs, iterations, validity and motion checks, path length, arrival, losses
and flights equal) and both arrivals; pooled per method, the culled share, the build and planning
time ratios, and the scenes whose runs are the same.
"""
import argparse
import glob
import json
import os
import sys

SAME_KEYS = ("solved_runs", "iterations_mean", "validity_checks_mean", "motion_checks_mean",
             "path_length_mean", "arrival_time_mean", "losses", "flights")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--wall-s", type=float, default=None)
    ap.add_argument("--command", default="")
    ap.add_argument("--variant", default="cull")
    a = ap.parse_args()
    suffix = "_" + a.variant + ".json"
    culled = sorted(glob.glob(os.path.join(a.dir, "*" + suffix)))
    if not culled:
        sys.exit(f"cull_summary.py: no <scene>{suffix} in {a.dir}")
    scenes, pooled = [], {}
    for f in culled:
        name = os.path.basename(f)[: -len(suffix)]
        plain_file = os.path.join(a.dir, name + ".json")
        if not os.path.exists(plain_file):
            sys.exit(f"cull_summary.py: {plain_file} is missing")
        c = {r["method"]: r for r in json.load(open(f))["rows"]}
        p = {r["method"]: r for r in json.load(open(plain_file))["rows"]}
        for m, cr in c.items():
            pr = p[m]
            same = all(pr[k] == cr[k] for k in SAME_KEYS)
            s = {"scene": name, "method": m, "slices": cr["slices"],
                 "culled": cr["culled_slices"],
                 "culled_share": cr["culled_slices"] / cr["slices"],
                 "spaces_s": pr["spaces_s"], "spaces_s_cull": cr["spaces_s"],
                 "area_change": cr["space_area_mean_m2"] / pr["space_area_mean_m2"] - 1.0,
                 "plan_ms": pr["plan_ms_mean"], "plan_ms_cull": cr["plan_ms_mean"],
                 "solved_runs": pr["solved_runs"], "solved_runs_cull": cr["solved_runs"],
                 "runs": pr["runs"],
                 "arrival_s": pr["arrival_time_mean"], "arrival_s_cull": cr["arrival_time_mean"],
                 "losses": pr["losses"], "losses_cull": cr["losses"],
                 "flights": pr["flights"], "flights_cull": cr["flights"],
                 "same_runs": same}
            scenes.append(s)
            q = pooled.setdefault(m, {"method": m, "scenes": 0, "same_runs": 0, "slices": 0,
                                      "culled": 0, "plan_ms": 0.0, "plan_ms_cull": 0.0,
                                      "spaces_s": 0.0, "spaces_s_cull": 0.0,
                                      "losses": 0, "losses_cull": 0, "flights": 0,
                                      "flights_cull": 0, "solved_runs": 0,
                                      "solved_runs_cull": 0})
            q["scenes"] += 1
            q["same_runs"] += 1 if same else 0
            for k in ("slices", "culled", "plan_ms", "plan_ms_cull", "spaces_s", "spaces_s_cull",
                      "losses", "losses_cull",
                      "flights", "flights_cull", "solved_runs", "solved_runs_cull"):
                q[k] += s[k]
    for q in pooled.values():
        q["culled_share"] = q["culled"] / q["slices"]
        q["plan_ms_ratio"] = q["plan_ms_cull"] / q["plan_ms"] if q["plan_ms"] else None
        q["spaces_s_ratio"] = q["spaces_s_cull"] / q["spaces_s"] if q["spaces_s"] else None
    out = {"command": a.command, "wall_s": a.wall_s, "scenes": scenes,
           "methods": list(pooled.values()),
           "provenance": json.load(open(culled[0]))["provenance"]}
    with open(os.path.join(a.dir, "summary.json"), "w") as fh:
        json.dump(out, fh, indent=1)
        fh.write("\n")
    v = a.variant
    md = [f"| scene | method | slices | culled | spaces s (none / {v}) | mean space change "
          f"| plan ms (none / {v}) | solved | same runs | arrival s (none / {v}) "
          f"| losses/flights (none / {v}) |",
          "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in scenes:
        md.append(
            f"| {s['scene']} | {s['method']} | {s['slices']} | {100 * s['culled_share']:.0f}% "
            f"| {s['spaces_s']:.2f} / {s['spaces_s_cull']:.2f} | {s['area_change']:+.1e} "
            f"| {s['plan_ms']:.0f} / {s['plan_ms_cull']:.0f} "
            f"| {s['solved_runs']}/{s['runs']} , {s['solved_runs_cull']}/{s['runs']} "
            f"| {'yes' if s['same_runs'] else 'no'} "
            f"| {fmt(s['arrival_s'])} / {fmt(s['arrival_s_cull'])} "
            f"| {s['losses']}/{s['flights']} , {s['losses_cull']}/{s['flights_cull']} |")
    md += ["", f"| method | scenes | same runs | slices culled | spaces' build time {v} / none "
           f"| planning time {v} / none | losses/flights (none / {v}) |",
           "|---|---|---|---|---|---|---|"]
    for q in pooled.values():
        md.append(f"| {q['method']} | {q['scenes']} | {q['same_runs']} "
                  f"| {100 * q['culled_share']:.0f}% of {q['slices']} "
                  f"| {fmt(q['spaces_s_ratio'], 2)} | {fmt(q['plan_ms_ratio'], 2)} "
                  f"| {q['losses']}/{q['flights']} , {q['losses_cull']}/{q['flights_cull']} |")
    with open(os.path.join(a.dir, "summary.md"), "w") as fh:
        fh.write("\n".join(md) + "\n")


def fmt(v, digits=1):
    return "n/a" if v is None else f"{v:.{digits}f}"


if __name__ == "__main__":
    main()
