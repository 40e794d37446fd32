#!/usr/bin/env python3
"""The tables of docs/performance.md from docs/performance/bench.json (scripts/benchmarks.sh:
Google Benchmark, medians of 3 repetitions), docs/performance/bench_checks_4820efd.json (the
collision checks of the build before the exact tube checks, measured the same day) and
docs/performance/peak_memory.json.

Usage: performance_tables.py generators|nn|checks|memory
"""
import json
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
UNIT = {"ns": 1e-9, "us": 1e-6, "ms": 1e-3, "s": 1.0}


def medians(name="bench.json"):
    d = json.load(open(os.path.join(ROOT, "docs", "performance", name)))
    out = {}
    for b in d["benchmarks"]:
        if b.get("aggregate_name") == "median":
            out[b["run_name"]] = b["real_time"] * UNIT[b["time_unit"]]
    return out


def ms(seconds):
    return f"{1e3 * seconds:.3f} ms" if seconds < 0.01 else f"{1e3 * seconds:.2f} ms"


def short(seconds):
    for unit, f in (("ns", 1e9), ("us", 1e6), ("ms", 1e3)):
        if seconds * f < 1000:
            return f"{seconds * f:.3g} {unit}"
    return f"{seconds:.3g} s"


def rate(seconds):
    r = 1.0 / seconds
    return f"{r / 1e6:.3g} M/s" if r >= 1e6 else f"{r / 1e3:.3g} k/s"


def generators(m):
    print("| benchmark | n = 100 | n = 2000 |")
    print("|---|---|---|")
    for name, label in (("bb", "`bb`"), ("ilp", "`ilp`"), ("expert", "`expert` (16 frames)"),
                        ("optimal", "`optimal` (coarse-to-fine)"), ("gauss", "`gauss`"),
                        ("multi", "`multi` (the two-lobe mixture)")):
        print(f"| {label} | {ms(m[f'generator/{name}/100'])} | {ms(m[f'generator/{name}/2000'])} |")
    for name, label in (("multi", "`multi`, three separated lobes (3 parts)"),
                        ("multi_gauss", "`multi-gauss`, three separated lobes")):
        print(f"| {label} | {ms(m[f'multiSplit/{name}/100'])} | {ms(m[f'multiSplit/{name}/2000'])} |")
    print(f"| KDE alone, 128 x 128 grid | {ms(m['kde/100/128'])} | {ms(m['kde/2000/128'])} |")
    print(f"| KDE alone, 256 x 256 grid | | {ms(m['kde/2000/256'])} |")
    cov = m["coverage"]
    print(f"| coverage of 100,000 points, one quadrilateral | {short(cov)} "
          f"({1e5 / cov / 1e6:.0f} M points/s) | |")


def nn(m):
    print("| benchmark | time per space | per call |")
    print("|---|---|---|")
    for model, label in (("family", "`nn/family` (shipped motion family model)"),
                         ("paper", "`nn/paper` (shipped motion paper model)")):
        for batch, threads in ((1, 1), (256, 1), (256, 2)):
            t = m[f"nn/{model}/{batch}/{threads}"]
            print(f"| {label}, batch {batch}, {threads} thread{'s' if threads > 1 else ''} | "
                  f"{ms(t / batch)} | {ms(t)} |")
    print(f"| `bb`, n = 100 (for comparison) | {ms(m['generator/bb/100'])} | |")


def checks(m):
    # The speed-up over 4820efd compares one day's runs (2026-12-18): 4820efd against d63c6f6.
    before, after = medians("bench_checks_4820efd.json"), medians("bench_checks_d63c6f6.json")
    print("| check | time | per second | 2026-12-18: 4820efd | 2026-12-18: d63c6f6 | speed-up |")
    print("|---|---|---|---|---|---|")
    for name, label in (
            ("planar_validity_20", "planar state validity (`FieldValidityChecker`)"),
            ("planar_motion_20", "planar straight motion (`SweptMotionValidator`, exact swept disc)"),
            ("dubins_motion_20", "planar Dubins motion (`SweptMotionValidator` along the arcs)"),
            ("spacetime_validity_20x12", "space-time state validity (`SpaceTimeValidityChecker`)"),
            ("spacetime_motion_20x12", "space-time straight motion (`SpaceTimeMotionValidator`)"),
            ("dubins_spacetime_motion_20x12", "space-time Dubins motion (along the arcs)")):
        t, b, a = m[f"check/{name}"], before[f"check/{name}"], after[f"check/{name}"]
        print(f"| {label} | {short(t)} | {rate(t)} | {short(b)} | {short(a)} | {b / a:.1f}x |")


def memory():
    d = json.load(open(os.path.join(ROOT, "docs", "performance", "peak_memory.json")))
    print("| command | invocation | peak RSS [MiB] | wall [m:s] |")
    print("|---|---|---|---|")
    for r in d["rows"]:
        print(f"| {r['name']} | `{r['invocation']}` | {r['peak_rss_mib']:.0f} | {r['wall']} |")


if __name__ == "__main__":
    what = sys.argv[1] if len(sys.argv) > 1 else ""
    if what == "memory":
        memory()
    elif what in ("generators", "nn", "checks"):
        globals()[what](medians())
    else:
        sys.exit(__doc__)
