#!/usr/bin/env python3
"""The README's compare table from `obspace compare --json` output (one alpha).

Usage: compare_table.py COMPARE.json ALPHA
"""
import json
import os
import sys

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")


def main(path, alpha):
    d = json.load(open(os.path.join(ROOT, path)))
    rows = [r for r in d["rows"] if abs(r["alpha"] - alpha) < 1e-9]
    optimal = next((r["area"] for r in rows if r["method"] == "optimal"), None)
    print(f"alpha = {alpha:.2f}; the KDE's {alpha:.2f} highest-density region, a lower bound for "
          f"any region of KDE mass alpha: {rows[0]['hdr_area']:.1f} m^2\n")
    print("| method | parts | area [m^2] | / optimal | coverage of the input | time [ms] |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        ratio = f"{r['area'] / optimal:.3f}" if optimal else "-"
        print(f"| {r['method']} | {len(r['parts'])} | {r['area']:.1f} | {ratio} | "
              f"{100 * r['coverage_of_input']:.2f}% | {r['ms']:.2f} |")


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]))
