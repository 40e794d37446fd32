#!/usr/bin/env python3
"""Risk-budget tables and picture of docs/planning.md ("Risk budgets"), from recorded JSON.

Reads the sweeps docs/planning/traffic_sweep_risk_D.json and the risk scenes
docs/planning/risk_SCENE_D.json (scripts/risk_sweep.sh, scripts/risk_scenes.sh) and writes
  docs/planning/risk_summary.md   one row per record and method row: solved runs, mean arrival
                                  (scenes where every row solved), arrival ratios, flights,
                                  losses, the pooled Wilson 95% upper bound and whether it holds D
  docs/planning/risk_targets.md   the issue's targets, measured (met or missed by how much)
  docs/img/risk_arrival.svg       mean arrival against D for each method row and record
Usage: risk_tables.py
"""
import glob
import json
import math
import os
import re

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
PLAN = os.path.join(ROOT, "docs", "planning")


def wilson_upper(k, n, z=1.96):
    if n == 0:
        return 1.0
    p = k / n
    d = 1 + z * z / n
    c = p + z * z / (2 * n)
    return min(1.0, (c + z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))) / d)


def records():
    """(name, D, per-scene list of row lists) for every recorded risk run, sorted."""
    out = []
    for path in sorted(glob.glob(os.path.join(PLAN, "traffic_sweep_risk_*.json"))):
        d = json.load(open(path))
        out.append(("traffic sweep 1-20", d["risk"], [s["rows"] for s in d["scenes"]]))
    for path in sorted(glob.glob(os.path.join(PLAN, "risk_*_*.json"))):
        m = re.match(r"risk_(.+)_([0-9.]+)\.json$", os.path.basename(path))
        if not m:
            continue
        d = json.load(open(path))
        rows = [{"method": r["method"], "runs": r["runs"], "solved_runs": r["solved_runs"],
                 "arrival_time_mean": r["arrival_time_mean"], "flights": r["flights"],
                 "losses": r["losses"], "not_flyable": r["not_flyable"],
                 "risk_spent": r["risk_spent"], "levels": r["levels"]} for r in d["rows"]]
        out.append((d["scene"], d["risk"], [rows]))
    return out


def summarise(scenes):
    methods = [r["method"] for r in scenes[0]]
    # The scenes where every row that solves somewhere in the record solved (rows that never
    # solve have no arrival to compare).
    live = [k for k in range(len(methods)) if any(s[k]["solved_runs"] > 0 for s in scenes)]
    common = [s for s in scenes if all(s[k]["solved_runs"] > 0 for k in live)]
    rows = []
    for k, m in enumerate(methods):
        solved = sum(s[k]["solved_runs"] for s in scenes)
        runs = sum(s[k]["runs"] for s in scenes)
        flights = sum(s[k]["flights"] for s in scenes)
        losses = sum(s[k]["losses"] for s in scenes)
        unfly = sum(s[k]["not_flyable"] for s in scenes)
        arrival = ((sum(s[k]["arrival_time_mean"] for s in common) / len(common))
                   if common and k in live else None)
        spent = [s[k]["risk_spent"] for s in scenes]
        rows.append({"method": m, "solved": solved, "runs": runs, "flights": flights,
                     "losses": losses, "not_flyable": unfly, "arrival_common": arrival,
                     "common_scenes": len(common), "spent_max": max(spent)})

    def ratio(a, b):
        both = [s for s in scenes if s[a]["solved_runs"] > 0 and s[b]["solved_runs"] > 0]
        if not both:
            return None, 0
        return sum(s[a]["arrival_time_mean"] / s[b]["arrival_time_mean"] for s in both) / len(both), len(both)

    index = {m: k for k, m in enumerate(methods)}
    for r in rows:
        k = index[r["method"]]
        r["vs_bb"] = ratio(k, index["bb"]) if "bb" in index else (None, 0)
        r["vs_nn"] = ratio(k, index["nn"]) if "nn" in index else (None, 0)
    return rows


def fmt(v, f="%.3f"):
    return "n/a" if v is None else f % v


def main():
    recs = records()
    lines = ["| record | D | row | solved | mean arrival [s] (scenes where every row that ever solves solved) | vs uniform bb "
             "| vs uniform nn | flights | losses (not-flyable counted) | pooled 95% upper | <= D | "
             "largest budget spent |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    targets = []
    series = {}
    for name, D, scenes in recs:
        rows = summarise(scenes)
        for r in rows:
            up = wilson_upper(r["losses"], r["flights"])
            vb, nb = r["vs_bb"]
            vn, nn = r["vs_nn"]
            lines.append(
                f"| {name} | {D:g} | {r['method']} | {r['solved']}/{r['runs']} | "
                f"{fmt(r['arrival_common'], '%.1f')} ({r['common_scenes']}) | "
                f"{fmt(vb) + 'x' if vb else 'n/a'} ({nb}) | {fmt(vn) + 'x' if vn else 'n/a'} ({nn}) | "
                f"{r['flights']} | {r['losses']} | {fmt(up, '%.4f') if r['flights'] else 'n/a'} | "
                f"{('yes' if up <= D else 'no') if r['flights'] else 'no flights'} | "
                f"{r['spent_max']:.4f} |")
            if r["arrival_common"] is not None:
                series.setdefault((name, r["method"]), []).append((D, r["arrival_common"]))
        by = {r["method"]: r for r in rows}
        if "nn+alloc" in by and "nn" in by and "bb" in by:
            a = by["nn+alloc"]
            vn, nn = a["vs_nn"]
            vb, nb = a["vs_bb"]
            pooled = [wilson_upper(r["losses"], r["flights"]) for r in rows if r["flights"]]
            worst = max(pooled) if pooled else None
            targets.append(
                f"| {name} | {D:g} | every row's pooled loss upper bound <= D | "
                f"{fmt(worst, '%.4f')} (rows with flights: {len(pooled)} of {len(rows)}) | "
                f"{'met' if pooled and worst <= D else ('missed by %.4f' % (worst - D) if pooled else 'not measurable: no flights')} |")
            targets.append(
                f"| {name} | {D:g} | nn+alloc arrival <= 0.90x uniform nn | "
                f"{fmt(vn) + 'x' if vn else 'n/a'} over {nn} scene(s) | "
                f"{('met' if vn <= 0.90 else 'missed by %.3f' % (vn - 0.90)) if vn else 'not measurable: never both solved'} |")
            targets.append(
                f"| {name} | {D:g} | nn+alloc arrival <= 0.80x uniform bb | "
                f"{fmt(vb) + 'x' if vb else 'n/a'} over {nb} scene(s) | "
                f"{('met' if vb <= 0.80 else 'missed by %.3f' % (vb - 0.80)) if vb else 'not measurable: never both solved'} |")
            targets.append(
                f"| {name} | {D:g} | nn+alloc solve rate >= uniform bb's | "
                f"{a['solved']}/{a['runs']} vs {by['bb']['solved']}/{by['bb']['runs']} | "
                f"{'met' if a['solved'] >= by['bb']['solved'] else 'missed by %d runs' % (by['bb']['solved'] - a['solved'])} |")
    # Pooled over every record at one D: the flights of one row are independent across records.
    pooled = {}
    for name, D, scenes in recs:
        for r in summarise(scenes):
            p = pooled.setdefault((D, r["method"]), [0, 0, 0])
            p[0] += r["flights"]
            p[1] += r["losses"]
            p[2] += 1
    lines += ["", "| D | row | records | flights (pooled) | losses | 95% upper | <= D |",
              "|---|---|---|---|---|---|---|"]
    for (D, m), (n, k, c) in sorted(pooled.items(), key=lambda x: (-x[0][0], x[0][1])):
        up = wilson_upper(k, n)
        lines.append(f"| {D:g} | {m} | {c} | {n} | {k} | {up:.4f} | "
                     f"{'yes' if n and up <= D else ('no' if n else 'no flights')} |")
    worst = {}
    for (D, m), (n, k, c) in pooled.items():
        up = wilson_upper(k, n) if n else None
        if up is not None:
            worst[D] = max(worst.get(D, 0.0), up)
    for D in sorted(worst, reverse=True):
        targets.append(f"| every record | {D:g} | pooled loss upper bound <= D, every row | "
                       f"{worst[D]:.4f} (worst row) | "
                       f"{'met' if worst[D] <= D else 'missed by %.4f' % (worst[D] - D)} |")
    with open(os.path.join(PLAN, "risk_summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(os.path.join(PLAN, "risk_targets.md"), "w") as f:
        f.write("| record | D | target | measured | result |\n|---|---|---|---|---|\n" +
                "\n".join(targets) + "\n")
    svg(series)


def svg(series):
    """Small multiples: one panel per record, mean arrival against D, a line per row."""
    records = sorted({name for name, _ in series})
    PW, PH, L, T, B = 300, 260, 60, 62, 40
    W, H = max(1, len(records)) * PW + 20, T + PH + B + 60
    colours = {"nn": "#1f77b4", "bb": "#d62728", "gauss": "#2ca02c"}
    xs = [0.01, 0.02, 0.05, 0.1]
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="10" y="18" font-size="14">Mean arrival against the flight-level risk budget D</text>',
           f'<text x="10" y="33" font-size="11">over the scenes where every row that ever solves '
           f'solved; dashed, open: allocated levels (docs/planning.md, "Risk budgets")</text>']
    for p, name in enumerate(records):
        x0 = 10 + p * PW
        rows = {m: sorted(v) for (n, m), v in series.items() if n == name}
        ys = [v for pts in rows.values() for _, v in pts]
        y0, y1 = math.floor(min(ys) - 2), math.ceil(max(ys) + 2)
        lx = lambda d: x0 + L + (math.log10(d) - math.log10(xs[0])) / (
            math.log10(xs[-1]) - math.log10(xs[0])) * (PW - L - 20)
        ly = lambda v: T + PH - (v - y0) / (y1 - y0) * PH
        out += [f'<text x="{x0 + L}" y="{T - 12}" font-size="13">{name}</text>',
                f'<line x1="{x0 + L}" y1="{T + PH}" x2="{x0 + PW - 20}" y2="{T + PH}" stroke="black"/>',
                f'<line x1="{x0 + L}" y1="{T}" x2="{x0 + L}" y2="{T + PH}" stroke="black"/>',
                f'<text x="{x0 + (L + PW) / 2}" y="{T + PH + 32}" text-anchor="middle">D (log scale)</text>',
                f'<text x="{x0 + 14}" y="{T + PH / 2}" transform="rotate(-90 {x0 + 14} {T + PH / 2})" '
                f'text-anchor="middle">mean arrival [s]</text>']
        for d in xs:
            out.append(f'<line x1="{lx(d):.1f}" y1="{T + PH}" x2="{lx(d):.1f}" y2="{T + PH + 5}" '
                       f'stroke="black"/><text x="{lx(d):.1f}" y="{T + PH + 17}" '
                       f'text-anchor="middle">{d:g}</text>')
        for k in range(5):
            v = y0 + (y1 - y0) * k / 4
            out.append(f'<line x1="{x0 + L - 5}" y1="{ly(v):.1f}" x2="{x0 + L}" y2="{ly(v):.1f}" '
                       f'stroke="black"/><text x="{x0 + L - 8}" y="{ly(v) + 4:.1f}" '
                       f'text-anchor="end">{v:.0f}</text>')
        for m, pts in sorted(rows.items()):
            c = colours.get(m.split("+")[0], "#555")
            dash = ' stroke-dasharray="6 4"' if "+alloc" in m else ""
            path = " ".join(f"{lx(d):.1f},{ly(v):.1f}" for d, v in pts)
            out.append(f'<polyline points="{path}" fill="none" stroke="{c}" stroke-width="2"{dash}/>')
            for d, v in pts:
                shape = (f'<rect x="{lx(d) - 3.5:.1f}" y="{ly(v) - 3.5:.1f}" width="7" height="7" '
                         f'fill="white" stroke="{c}" stroke-width="1.5"/>' if "+alloc" in m else
                         f'<circle cx="{lx(d):.1f}" cy="{ly(v):.1f}" r="3.5" fill="{c}"/>')
                out.append(shape)
    lx0, ly0 = 10 + L, T + PH + 55
    for k, m in enumerate(["nn", "nn+alloc", "bb", "bb+alloc", "gauss", "gauss+alloc"]):
        c = colours[m.split("+")[0]]
        dash = ' stroke-dasharray="6 4"' if "+alloc" in m else ""
        x = lx0 + k * 140
        out.append(f'<line x1="{x}" y1="{ly0}" x2="{x + 30}" y2="{ly0}" stroke="{c}" '
                   f'stroke-width="2"{dash}/><text x="{x + 36}" y="{ly0 + 4}">{m}</text>')
    if not records:
        out.append(f'<text x="20" y="{H / 2}">no record where a row solved</text>')
    out.append("</svg>")
    with open(os.path.join(ROOT, "docs", "img", "risk_arrival.svg"), "w") as f:
        f.write("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
