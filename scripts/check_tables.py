#!/usr/bin/env python3
"""Regenerates recorded evaluation tables and compares them with docs/results/*.json, to show
that a change (a refactor) changes no result. Each JSON's command is rebuilt from the file itself
(family, protocol, methods in row order, alphas, tasks, truth, seeds, instances, calibration);
every row field except the timing (mean_ms) must be equal.

Usage: scripts/check_tables.py [PATTERN ...]   (substrings of file names; default: all)
       e.g. scripts/check_tables.py _nn calibrated    (the short ones, about 7 minutes)
Writes the regenerated files to build/check_tables/ and exits 1 on any difference."""
import json
import os
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
RES = os.path.join(ROOT, "docs", "results")
OUT = os.path.join(ROOT, "build", "check_tables")
# The fields allowed to differ between two runs of one command: the shared list.
_FIELDS = json.load(open(os.path.join(ROOT, "scripts", "run_specific_fields.json")))
TIMING = set(_FIELDS["timing"])


def command(d, out):
    methods, alphas = [], []
    for r in d["rows"]:
        label = "%s:%d" % (r["method"], r["samples"])
        if label not in methods:
            methods.append(label)
        if r["alpha"] not in alphas:
            alphas.append(r["alpha"])
    cmd = [os.path.join(ROOT, "build", "bin", "obspace"), "evaluate", "--family", d["family"],
           "--protocol", d["protocol"], "--methods", ",".join(methods),
           "--alphas", ",".join(repr(a) for a in alphas), "--tasks", str(d["rows"][0]["tasks"]),
           "--truth", str(d["truth"]), "--seed", str(d["seed"]),
           "--instance-seed", str(d["instance_seed"]), "--json", out]
    if d["protocol"] == "family":
        cmd += ["--instances", str(d["instances"])]
    if d.get("calibrate", 0.0) > 0.0:
        cmd += ["--calibrate-to", repr(d["calibrate"]), "--calibration-tasks", "200"]
    if d.get("certify_delta", 0.0) > 0.0:
        cmd += ["--certify", repr(d["certify_delta"]),
                "--certify-rule", d.get("certify_rule", "conditional"),
                "--calibration-instances", str(d["calibration_instances"])]
        if d.get("certify_rule", "conditional") == "conditional":
            cmd += ["--certify-confidence", repr(d["certify_confidence_delta"])]
    return cmd


def main():
    patterns = sys.argv[1:]
    os.makedirs(OUT, exist_ok=True)
    failed = 0
    for name in sorted(os.listdir(RES)):
        if not name.endswith(".json") or (patterns and not any(p in name for p in patterns)):
            continue
        recorded = json.load(open(os.path.join(RES, name)))
        out = os.path.join(OUT, name)
        cmd = command(recorded, out)
        t0 = time.time()
        subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        now = json.load(open(out))
        diffs = []
        if len(now["rows"]) != len(recorded["rows"]):
            diffs.append("row count %d != %d" % (len(now["rows"]), len(recorded["rows"])))
        for a, b in zip(recorded["rows"], now["rows"]):
            for k in a:
                if k not in TIMING and a[k] != b.get(k):
                    diffs.append("%s:%s alpha %s %s: %r != %r" % (a["method"], a["samples"],
                                                                  a["alpha"], k, a[k], b.get(k)))
        status = "same" if not diffs else "DIFFERENT (%d fields)" % len(diffs)
        print("%-32s %-22s %6.0f s  %s" % (name, status, time.time() - t0, " ".join(cmd[1:])),
              flush=True)
        for line in diffs[:10]:
            print("    " + line)
        failed += bool(diffs)
    sys.exit(1 if failed else 0)


if __name__ == "__main__":
    main()
