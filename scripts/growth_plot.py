#!/usr/bin/env python3
"""docs/img/growth.svg: the growth benchmarks (docs/performance/bench_growth.json, made by
`scripts/benchmarks.sh --filter 'growth/' --out docs/performance/bench_growth.json --no-memory`)
on log-log axes: time per check against the obstacle count (left) and the same over its time at
20 obstacles (right, with issue 24's target: at most 3x, i.e. at least 1/3 of the rate).

Usage: growth_plot.py [--check]   (--check: fail if the picture on disk differs)
"""
import json
import math
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
SOURCE = os.path.join(ROOT, "docs", "performance", "bench_growth.json")
OUT = os.path.join(ROOT, "docs", "img", "growth.svg")
UNIT = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
SERIES = [  # run_name prefix, label, colour, dashed
    ("growth/planar_validity", "planar validity", "#1f77b4", False),
    ("growth/planar_motion", "planar motion", "#17becf", False),
    ("growth/spacetime_validity", "space-time validity", "#d62728", False),
    ("growth/spacetime_motion", "space-time motion", "#ff7f0e", False),
    ("growth/dubins_spacetime_motion", "Dubins space-time motion", "#2ca02c", False),
    ("growth/spacetime_validity_local", "space-time validity, local queries", "#d62728", True),
    ("growth/spacetime_motion_local", "space-time motion, local queries", "#ff7f0e", True),
]


def medians():
    out = {}
    for b in json.load(open(SOURCE))["benchmarks"]:
        if b.get("aggregate_name") == "median":
            prefix, _, n = b["run_name"].rpartition("/")
            out.setdefault(prefix, {})[int(n)] = b["real_time"] * UNIT[b["time_unit"]]
    return out


def panel(out, x0, title, ylabel, series, lo, hi, target=None):
    PW, PH, L, T = 420, 300, 62, 80
    xs = [20, 200, 2000, 20000]
    lx = lambda n: x0 + L + (math.log10(n) - math.log10(xs[0])) / 3.0 * (PW - L - 20)
    ly = lambda v: T + PH - (math.log10(v) - math.log10(lo)) / (math.log10(hi) - math.log10(lo)) * PH
    out += [f'<text x="{x0 + L}" y="{T - 14}" font-size="13">{title}</text>',
            f'<line x1="{x0 + L}" y1="{T + PH}" x2="{x0 + PW - 20}" y2="{T + PH}" stroke="black"/>',
            f'<line x1="{x0 + L}" y1="{T}" x2="{x0 + L}" y2="{T + PH}" stroke="black"/>',
            f'<text x="{x0 + (L + PW) / 2}" y="{T + PH + 34}" text-anchor="middle">obstacles (log scale)</text>',
            f'<text x="{x0 + 14}" y="{T + PH / 2}" transform="rotate(-90 {x0 + 14} {T + PH / 2})" '
            f'text-anchor="middle">{ylabel}</text>']
    for n in xs:
        out.append(f'<line x1="{lx(n):.1f}" y1="{T + PH}" x2="{lx(n):.1f}" y2="{T + PH + 5}" stroke="black"/>'
                   f'<text x="{lx(n):.1f}" y="{T + PH + 18}" text-anchor="middle">{n:,}</text>')
    e = math.floor(math.log10(lo))
    while 10 ** e <= hi * 1.0001:
        for m in (1, 2, 5):
            v = m * 10 ** e
            if lo <= v <= hi:
                out.append(f'<line x1="{x0 + L - 5}" y1="{ly(v):.1f}" x2="{x0 + L}" y2="{ly(v):.1f}" '
                           f'stroke="black"/><text x="{x0 + L - 8}" y="{ly(v) + 4:.1f}" '
                           f'text-anchor="end">{v:g}</text>')
        e += 1
    if target is not None:
        out.append(f'<line x1="{x0 + L}" y1="{ly(target):.1f}" x2="{x0 + PW - 20}" y2="{ly(target):.1f}" '
                   f'stroke="#888" stroke-dasharray="2 3"/><text x="{x0 + PW - 22}" '
                   f'y="{ly(target) - 5:.1f}" text-anchor="end" fill="#555">target: 3x</text>')
    for name, (label, colour, dashed, pts) in series.items():
        dash = ' stroke-dasharray="6 4"' if dashed else ""
        path = " ".join(f"{lx(n):.1f},{ly(v):.1f}" for n, v in pts)
        out.append(f'<polyline points="{path}" fill="none" stroke="{colour}" stroke-width="2"{dash}/>')
        for n, v in pts:
            fill = "white" if dashed else colour
            out.append(f'<circle cx="{lx(n):.1f}" cy="{ly(v):.1f}" r="3.5" fill="{fill}" '
                       f'stroke="{colour}" stroke-width="1.5"/>')


def render():
    data = medians()
    absolute, relative = {}, {}
    for prefix, label, colour, dashed in SERIES:
        pts = sorted(data.get(prefix, {}).items())
        if len(pts) < 2 or pts[0][0] != 20:
            continue
        absolute[prefix] = (label, colour, dashed, pts)
        relative[prefix] = (label, colour, dashed, [(n, v / pts[0][1]) for n, v in pts])
    if not absolute:
        sys.exit(f"growth_plot: no growth/* medians in {SOURCE}")
    values = [v for _, _, _, p in absolute.values() for _, v in p]
    W, H = 2 * 420 + 30, 80 + 300 + 50 + 20 * ((len(absolute) + 1) // 2) + 30
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" '
           f'font-family="sans-serif" font-size="12">',
           f'<rect width="{W}" height="{H}" fill="white"/>',
           '<text x="10" y="18" font-size="14">Collision checks against the obstacle count '
           '(fixed density; medians of 3, bench_growth.json)</text>',
           '<text x="10" y="34" font-size="11">dashed, open: queries confined to the central '
           '200 m x 200 m (the data a query reads stays in the caches)</text>']
    panel(out, 10, "time per check", "ns per check (log scale)", absolute,
          10 ** math.floor(math.log10(min(values))), 10 ** math.ceil(math.log10(max(values))))
    rel = [v for _, _, _, p in relative.values() for _, v in p]
    panel(out, 440, "time per check over its time at 20 obstacles", "slowdown (log scale)",
          relative, 0.5, max(10.0, 10 ** math.ceil(math.log10(max(rel)))), target=3.0)
    y = 80 + 300 + 60
    for k, (label, colour, dashed, _) in enumerate(absolute.values()):
        x, yy = 72 + (k % 2) * 420, y + (k // 2) * 20
        dash = ' stroke-dasharray="6 4"' if dashed else ""
        out.append(f'<line x1="{x}" y1="{yy}" x2="{x + 30}" y2="{yy}" stroke="{colour}" '
                   f'stroke-width="2"{dash}/><text x="{x + 36}" y="{yy + 4}">{label}</text>')
    out.append("</svg>")
    return "\n".join(out) + "\n"


def main():
    text = render()
    if "--check" in sys.argv[1:]:
        if not os.path.exists(OUT) or open(OUT).read() != text:
            sys.exit(f"growth_plot: {OUT} is not the picture of {SOURCE}; run scripts/growth_plot.py")
        return
    with open(OUT, "w") as f:
        f.write(text)


if __name__ == "__main__":
    main()
