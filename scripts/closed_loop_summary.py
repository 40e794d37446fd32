#!/usr/bin/env python3
"""Pools the closed-loop scene results of scripts/closed_loop.sh (docs/planning.md, "Closed loop").

Reads every DIR/<scene>.json written by `obspace plan --closed-loop` and writes DIR/summary.json
and DIR/summary.md: per scene and method the open- and closed-loop flown arrival, losses, replans
and replan latency; per method, pooled over the scenes where its open-loop plan was solved, the
closed/open arrival ratio (mean over scenes), losses with their 95% Wilson upper bound, replans per
flight, latency percentiles over every replan, and the predicted spaces' coverage of the true
positions; and the issue's three comparisons for nn.
"""
import argparse
import glob
import json
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import track_coverage  # noqa: E402  (its Wilson interval)


def wilson(k, n):
    if n == 0:
        return None
    lo, hi = track_coverage.wilson(k, n)
    return max(0.0, lo), min(1.0, hi)


def direct_arrival(scene_file):
    """The earliest arrival any plan can have [s]: straight to the goal tolerance at top speed."""
    text = open(scene_file).read()

    def field(key):
        return re.search(r"^\s+" + key + r":\s*(\[[^\]]*\]|[-\d.]+)", text, re.M).group(1)

    start, goal = (json.loads(field(k)) for k in ("start", "goal"))
    distance = math.hypot(goal[0] - start[0], goal[1] - start[1])
    return (distance - float(field("goal_tolerance"))) / float(field("speed"))


def quantile(sorted_values, q):
    if not sorted_values:
        return None
    rank = max(1, math.ceil(q * len(sorted_values)))
    return sorted_values[min(rank, len(sorted_values)) - 1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("dir")
    ap.add_argument("--wall-s", type=float, default=None)
    ap.add_argument("--command", default="")
    a = ap.parse_args()
    files = sorted(f for f in glob.glob(os.path.join(a.dir, "*.json"))
                   if not f.endswith("summary.json"))
    if not files:
        sys.exit(f"closed_loop_summary.py: no scene JSON in {a.dir}")
    scenes, pooled = [], {}
    direct_cache = {}

    def direct(scene_file):
        if scene_file not in direct_cache:
            direct_cache[scene_file] = direct_arrival(scene_file)
        return direct_cache[scene_file]

    for f in files:
        j = json.load(open(f))
        rows = {r["method"]: r for r in j["rows"]}
        name = os.path.basename(f)[:-5]
        for m in [r["method"] for r in j["rows"] if not r["method"].endswith("+cl")]:
            o, c = rows[m], rows[m + "+cl"]
            s = {"scene": name, "method": m, "solved": o["solved_runs"] > 0,
                 "open_arrival_s": o.get("flown_arrival_mean"),
                 "closed_arrival_s": c.get("flown_arrival_mean"),
                 "open_losses": o["losses"], "open_flights": o["flights"],
                 "closed_losses": c["losses"], "closed_flights": c["flights"],
                 "replans_per_flight": c.get("replans_mean"),
                 "adopted_per_flight": c.get("adopted_mean"),
                 "untracked_flights": c.get("untracked_flights"),
                 "stuck_ticks": c.get("stuck_ticks"),
                 "replan_ms_p99": c.get("replan_ms_p99"),
                 "coverage": c.get("coverage")}
            s["ratio"] = (s["closed_arrival_s"] / s["open_arrival_s"]
                          if s["solved"] and s["open_arrival_s"] and s["closed_arrival_s"] else None)
            # How much of the open loop's delay over the straight line the closed loop removed.
            s["direct_arrival_s"] = direct(j["scene_file"])
            slack = (s["open_arrival_s"] or 0.0) - s["direct_arrival_s"]
            s["delay_removed"] = ((s["open_arrival_s"] - s["closed_arrival_s"]) / slack
                                  if s["ratio"] is not None and slack > 1e-9 else None)
            scenes.append(s)
            p = pooled.setdefault(m, {"method": m, "scenes": 0, "ratios": [], "open_losses": 0,
                                      "open_flights": 0, "closed_losses": 0, "closed_flights": 0,
                                      "replans": 0.0, "latency": [], "covered": 0.0,
                                      "checked": 0, "untracked": 0, "stuck": 0,
                                      "closed_arrivals": {}, "direct_ratios": [],
                                      "delay_removed": []})
            if not s["solved"]:
                continue
            p["scenes"] += 1
            if s["ratio"] is not None:
                p["ratios"].append(s["ratio"])
                p["direct_ratios"].append(s["direct_arrival_s"] / s["open_arrival_s"])
            if s["delay_removed"] is not None:
                p["delay_removed"].append(s["delay_removed"])
            p["open_losses"] += o["losses"]
            p["open_flights"] += o["flights"]
            p["closed_losses"] += c["losses"]
            p["closed_flights"] += c["flights"]
            p["replans"] += (c.get("replans_mean") or 0.0) * c["flights"]
            p["latency"] += c.get("replan_ms", [])
            p["covered"] += (c.get("coverage") or 0.0) * c.get("coverage_slices", 0)
            p["checked"] += c.get("coverage_slices", 0)
            p["untracked"] += c.get("untracked_flights") or 0
            p["stuck"] += c.get("stuck_ticks") or 0
            p["closed_arrivals"][name] = s["closed_arrival_s"]
    methods = []
    for m, p in pooled.items():
        lat = sorted(p["latency"])
        r = p["ratios"]
        methods.append({
            "method": m, "scenes_solved": p["scenes"],
            "arrival_ratio_mean": sum(r) / len(r) if r else None,
            "arrival_ratio_worst": max(r) if r else None,
            # the best any plan could do: the straight line's arrival over the open loop's
            "direct_over_open_mean": (sum(p["direct_ratios"]) / len(p["direct_ratios"])
                                      if p["direct_ratios"] else None),
            "delay_removed_mean": (sum(p["delay_removed"]) / len(p["delay_removed"])
                                   if p["delay_removed"] else None),
            "open_losses": p["open_losses"], "open_flights": p["open_flights"],
            "open_los_interval95": wilson(p["open_losses"], p["open_flights"]),
            "closed_losses": p["closed_losses"], "closed_flights": p["closed_flights"],
            "closed_los_interval95": wilson(p["closed_losses"], p["closed_flights"]),
            "replans_per_flight": p["replans"] / p["closed_flights"] if p["closed_flights"] else None,
            "replans": len(lat),
            "replan_ms_p50": quantile(lat, 0.5), "replan_ms_p99": quantile(lat, 0.99),
            "replan_ms_max": lat[-1] if lat else None,
            "coverage": p["covered"] / p["checked"] if p["checked"] else None,
            "untracked_flights": p["untracked"], "stuck_ticks": p["stuck"]})
    by = {m["method"]: m for m in methods}
    checks = {}
    if "nn" in by:
        nn = by["nn"]
        checks["nn_closed_over_open_arrival"] = nn["arrival_ratio_mean"]
        checks["nn_replan_p99_ms"] = nn["replan_ms_p99"]
        if "bb" in pooled:
            common = [s for s in pooled["nn"]["closed_arrivals"] if s in pooled["bb"]["closed_arrivals"]]
            ratios = [pooled["nn"]["closed_arrivals"][s] / pooled["bb"]["closed_arrivals"][s]
                      for s in common]
            checks["nn_closed_over_bb_closed_arrival"] = sum(ratios) / len(ratios) if ratios else None
            checks["nn_bb_common_scenes"] = len(common)
    summary = {"command": a.command, "wall_s": a.wall_s, "scenes": scenes, "methods": methods,
               "checks": checks,
               "provenance": json.load(open(files[0]))["provenance"] if files else None}
    json.dump(summary, open(os.path.join(a.dir, "summary.json"), "w"), indent=2)
    open(os.path.join(a.dir, "summary.json"), "a").write("\n")

    def f(v, fmt="{:.3f}"):
        return "n/a" if v is None else fmt.format(v)

    lines = ["| method | scenes solved | closed/open arrival (mean, worst) | straight line/open | "
             "delay removed | open losses | closed losses (95% interval) | replans/flight | "
             "replan ms p50 / p99 / max | coverage |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for m in methods:
        ci = m["closed_los_interval95"]
        lines.append(
            f"| {m['method']} | {m['scenes_solved']} | {f(m['arrival_ratio_mean'])}, "
            f"{f(m['arrival_ratio_worst'])} | {f(m['direct_over_open_mean'])} | "
            f"{f(m['delay_removed_mean'])} | {m['open_losses']}/{m['open_flights']} | "
            f"{m['closed_losses']}/{m['closed_flights']} ({f(ci[0] if ci else None)}-"
            f"{f(ci[1] if ci else None)}) | {f(m['replans_per_flight'], '{:.1f}')} | "
            f"{f(m['replan_ms_p50'], '{:.0f}')} / {f(m['replan_ms_p99'], '{:.0f}')} / "
            f"{f(m['replan_ms_max'], '{:.0f}')} | {f(m['coverage'])} |")
    open(os.path.join(a.dir, "summary.md"), "w").write("\n".join(lines) + "\n")
    per = ["| scene | method | open arrival [s] | closed arrival [s] | closed/open | straight line [s] | "
           "losses open / closed | replans/flight | replan ms p99 | coverage |",
           "|---|---|---|---|---|---|---|---|---|---|"]
    for s in scenes:
        if not s["solved"]:
            per.append(f"| {s['scene']} | {s['method']} | not solved | | | {s['direct_arrival_s']:.1f} | | | | |")
            continue
        per.append(
            f"| {s['scene']} | {s['method']} | {f(s['open_arrival_s'], '{:.1f}')} | "
            f"{f(s['closed_arrival_s'], '{:.1f}')} | {f(s['ratio'])} | {s['direct_arrival_s']:.1f} | "
            f"{s['open_losses']}/{s['open_flights']} / {s['closed_losses']}/{s['closed_flights']} | "
            f"{f(s['replans_per_flight'], '{:.1f}')} | {f(s['replan_ms_p99'], '{:.0f}')} | "
            f"{f(s['coverage'])} |")
    open(os.path.join(a.dir, "scenes.md"), "w").write("\n".join(per) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    main()
