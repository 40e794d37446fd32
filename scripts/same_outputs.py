#!/usr/bin/env python3
"""Compares the outputs of a one-process and a sharded run (scripts/scale_speedup.sh).

JSON: equal once the run-specific fields (scripts/run_specific_fields.json) are masked. Models: the largest difference
of the calibrated scales and of the last training loss (data-parallel training matches within a
tolerance, not bytes). Anything else: the bytes.
Usage: same_outputs.py A B   (prints one word or a short phrase for the table)
"""
import json
import os
import sys

# The fields allowed to differ between two runs of one command: the shared list.
_FIELDS = json.load(open(os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                      "run_specific_fields.json")))
TIMING, PROVENANCE = set(_FIELDS["timing"]), set(_FIELDS["provenance"])


def masked(node, in_provenance=False):
    if isinstance(node, dict):
        return {k: None if k in TIMING or (in_provenance and k in PROVENANCE)
                else masked(v, in_provenance or k == "provenance") for k, v in node.items()}
    if isinstance(node, list):
        return [masked(v, in_provenance) for v in node]
    return node


def main(a, b):
    if a.endswith(".json"):
        same = masked(json.load(open(a))) == masked(json.load(open(b)))
        return "identical (timing aside)" if same else "DIFFERENT"
    if a.endswith(".obsnn"):
        ma, mb = json.load(open(a + ".json")), json.load(open(b + ".json"))
        ds = max(abs(x - y) for x, y in zip(ma["scales"], mb["scales"]))
        dl = abs(ma["last_losses"][-1] - mb["last_losses"][-1])
        return f"scales within {ds:.1e}, last loss within {dl:.1e}"
    return "identical bytes" if open(a, "rb").read() == open(b, "rb").read() else "DIFFERENT"


if __name__ == "__main__":
    print(main(sys.argv[1], sys.argv[2]))
