#!/usr/bin/env python3
"""Measured coverage of the shipped track certificates on fresh instances (docs/planning.md,
"Risk budgets").

The fresh scores come from the same calibration under another seed (scripts/track_certificates.sh
--fresh DIR K): each is one fresh instance's track score, so the share at or below a shipped
certificate's scale at level a is its coverage there, with a Wilson 95% interval. Under the
guarantee that share is Beta-binomial about a (mean >= a); the table marks a level "below" when
even the interval's upper end is under a.

Writes docs/planning/NAME.{json,md} (NAME: track_coverage by default). Certificates without a
fresh counterpart in FRESH_DIR are left out.
Usage: track_coverage.py FRESH_DIR [NAME]
"""
import glob
import json
import math
import os
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHIPPED = os.path.join(ROOT, "scenarios", "certificates", "track")
LEVELS = [0.9, 0.95, 0.98, 0.99, 0.995, 0.998, 0.999]


def wilson(k, n, z=1.96):
    p = k / n
    d = 1 + z * z / n
    c = p + z * z / (2 * n)
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (c - h) / d, (c + h) / d


def scale_at(scores, level):
    k = math.ceil((len(scores) + 1) * level - 1e-9)
    return scores[k - 1] if k <= len(scores) else None


def main():
    fresh_dir = sys.argv[1]
    name_out = sys.argv[2] if len(sys.argv) > 2 else "track_coverage"
    rows, table = [], []
    for sub in ["", "motion_crossing"]:
        for path in sorted(glob.glob(os.path.join(SHIPPED, sub, "*.track.json"))):
            name = os.path.join(sub, os.path.basename(path))
            fresh_path = os.path.join(fresh_dir, name)
            if not os.path.exists(fresh_path):
                continue
            cert, fresh = json.load(open(path)), json.load(open(fresh_path))
            assert cert["identity"] == fresh["identity"], name
            n = len(fresh["scores"])
            for a in LEVELS:
                s = scale_at(cert["scores"], a)
                if s is None:
                    continue
                held = sum(x <= s for x in fresh["scores"])
                lo, hi = wilson(held, n)
                rows.append({"certificate": name, "method": cert["method"],
                             "family": cert["family"], "level": a, "scale": s, "fresh": n,
                             "held": held, "share": held / n, "wilson95": [lo, hi]})
                table.append(f"| {name} | {a:g} | {s:.3f} | {held}/{n} = {held / n:.4f} | "
                             f"[{lo:.3f}, {hi:.3f}] | {'below' if hi < a else 'holds'} |")
    prov = dict(fresh["provenance"])
    prov["derived_by"] = "scripts/track_coverage.py " + " ".join(sys.argv[1:])
    out = {"kind": "track certificate coverage on fresh instances", "rows": rows,
           "provenance": prov}
    with open(os.path.join(ROOT, "docs", "planning", name_out + ".json"), "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    with open(os.path.join(ROOT, "docs", "planning", name_out + ".md"), "w") as f:
        f.write("| certificate | level a | scale | fresh tracks held | Wilson 95% | vs a |\n"
                "|---|---|---|---|---|---|\n" + "\n".join(table) + "\n")


if __name__ == "__main__":
    main()
