#!/usr/bin/env python3
"""Writes a plan's wall time and peak memory as JSON, from the GNU `time -v` output of its command.

Usage: plan_resources.py TIME_OUTPUT PLAN_JSON OUT_JSON COMMAND [KEY=INTEGER ...]

The record holds the KEY=INTEGER fields given (e.g. obstacles=5000), the command, wall_s,
peak_rss_mib and the plan's own provenance (what made the numbers). Used by
scripts/airspace_scenes.sh and scripts/airspace_aircraft.sh.
"""
import json
import re
import sys


def main(argv):
    if len(argv) < 5:
        sys.exit(__doc__)
    timing, plan, out, command = open(argv[1]).read(), argv[2], argv[3], argv[4]
    record = {}
    for field in argv[5:]:
        key, _, value = field.partition("=")
        record[key] = int(value)
    rss = int(re.search(r"Maximum resident set size \(kbytes\): (\d+)", timing).group(1))
    wall = re.search(r"Elapsed \(wall clock\) time \(h:mm:ss or m:ss\): ([\d:.]+)", timing).group(1)
    parts = [float(p) for p in wall.split(":")]
    record.update({"command": command,
                   "wall_s": sum(p * 60 ** k for k, p in enumerate(reversed(parts))),
                   "peak_rss_mib": rss / 1024.0,
                   "provenance": json.load(open(plan))["provenance"]})
    with open(out, "w") as f:
        json.dump(record, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    main(sys.argv)
