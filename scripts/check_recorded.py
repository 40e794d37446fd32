#!/usr/bin/env python3
"""Checks that every recorded result names what made it, and that it is today's (CTest:
recorded_results; docs/architecture.md, "Provenance").

- Every shipped model's sidecar manifest names the checksum of the model file beside it.
- Every recorded JSON (docs/results/**, docs/planning/{,closed_loop/,cull/,batch/}*.json,
  scenarios/certificates/{,track/}*.json,
  docs/performance/*.json) carries a provenance object with the keys every output has; every
  model it names (provenance.models, and any identity's *model_fnv1a64) is a shipped model, or,
  under docs/results/D/ (ablation, retrain), a variant recorded in that folder's variants.json.
- Every certificate names the identity of the generator it was made for.
- A file listed in scripts/pending_results.json (not yet regenerated, with the reason) is
  reported, not checked; a listed file that carries a provenance is a problem (drop its entry).
- The tables and numbers of README.md and docs/ equal their JSON (scripts/doc_tables.py --check),
  and docs/img/growth.svg is the picture of bench_growth.json (scripts/growth_plot.py --check).

Usage: check_recorded.py   (exit 1 with one line per problem)
"""
import fnmatch
import glob
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
KEYS = {"obspace_version", "revision", "dirty", "command", "seeds", "generators", "models"}


def fnv1a64(path):
    h = 0xcbf29ce484222325
    for b in open(path, "rb").read():
        h = ((h ^ b) * 0x100000001b3) & 0xFFFFFFFFFFFFFFFF
    return "%016x" % h


def models_named(node, found):
    """Every value of a key ending in model_fnv1a64, and every provenance model, in the tree."""
    if isinstance(node, dict):
        for k, v in node.items():
            if k.endswith("model_fnv1a64") and isinstance(v, str):
                found.add(v)
            elif k == "models" and isinstance(v, list):
                found.update(m["fnv1a64"] for m in v if isinstance(m, dict) and "fnv1a64" in m)
            else:
                models_named(v, found)
    elif isinstance(node, list):
        for v in node:
            models_named(v, found)
    return found


def main():
    problems = []
    shipped = {}
    for manifest in sorted(glob.glob(os.path.join(ROOT, "scenarios", "models", "*.obsnn.json"))):
        model = manifest[:-5]
        m = json.load(open(manifest))
        want = fnv1a64(model)
        if "%016x" % m.get("model_fnv1a64", 0) != want:
            problems.append(f"{os.path.relpath(manifest, ROOT)}: model_fnv1a64 is not the "
                            f"checksum of {os.path.basename(model)} ({want})")
        shipped[want] = os.path.basename(model)
    # Trained variants, each allowed in its own folder: docs/results/D/variants.json.
    variants = {}  # D -> {checksum: name}
    for path in sorted(glob.glob(os.path.join(ROOT, "docs", "results", "*", "variants.json"))):
        variants[os.path.basename(os.path.dirname(path))] = {
            v["model_fnv1a64"]: name for name, v in json.load(open(path))["variants"].items()}

    recorded = sorted(
        glob.glob(os.path.join(ROOT, "docs", "results", "**", "*.json"), recursive=True) +
        glob.glob(os.path.join(ROOT, "docs", "planning", "*.json")) +
        glob.glob(os.path.join(ROOT, "docs", "planning", "closed_loop", "*.json")) +
        glob.glob(os.path.join(ROOT, "docs", "planning", "cull", "*.json")) +
        glob.glob(os.path.join(ROOT, "docs", "planning", "batch", "*.json")) +
        glob.glob(os.path.join(ROOT, "docs", "performance", "*.json")) +
        glob.glob(os.path.join(ROOT, "scenarios", "certificates", "*.json")) +
        glob.glob(os.path.join(ROOT, "scenarios", "certificates", "track", "*.json")))
    pending = json.load(open(os.path.join(ROOT, "scripts", "pending_results.json")))["pending"]
    waiting = {}
    for path in recorded:
        rel = os.path.relpath(path, ROOT)
        if rel.endswith(("variants.json", "regeneration.json")):
            continue
        d = json.load(open(path))
        p = d.get("provenance")
        entry = next((e for e in pending if fnmatch.fnmatch(rel, e["glob"])), None)
        if entry is not None:
            if isinstance(p, dict):
                problems.append(f"{rel}: carries a provenance but is listed as pending in "
                                f"scripts/pending_results.json ({entry['glob']}): drop the entry")
            else:
                waiting.setdefault(entry["glob"], []).append(rel)
            continue
        if not isinstance(p, dict) or not KEYS <= set(p):
            problems.append(f"{rel}: no provenance with the keys {sorted(KEYS)}")
            continue
        allowed = dict(shipped)
        parts = rel.split(os.sep)
        if parts[:2] == ["docs", "results"] and len(parts) > 3:
            allowed.update(variants.get(parts[2], {}))
        for fnv in sorted(models_named(d, set())):
            if fnv not in allowed:
                problems.append(f"{rel}: names model {fnv}, neither a shipped model nor a "
                                f"recorded variant (regenerate it: scripts/regenerate_results.sh)")
        if rel.startswith("scenarios"):
            if "identity" not in d or "method" not in d["identity"]:
                problems.append(f"{rel}: the certificate names no generator identity")

    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "doc_tables.py"), "--check"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        problems += [line for line in r.stderr.splitlines() if "differs" in line or "Error" in line]
        if not any("differs" in line for line in r.stderr.splitlines()):
            problems.append("doc_tables.py --check failed: " + r.stderr.strip()[-500:])
    # Pictures drawn from recorded JSON: the growth plot is that of bench_growth.json.
    r = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "growth_plot.py"), "--check"],
                       capture_output=True, text=True)
    if r.returncode != 0:
        problems.append(r.stderr.strip()[-300:] or "growth_plot.py --check failed")
    for line in problems:
        print("check_recorded: " + line, file=sys.stderr)
    for entry in pending:
        if entry["glob"] in waiting:
            print(f"check_recorded: pending, not checked: {len(waiting[entry['glob']])} files "
                  f"{entry['glob']}: {entry['reason']}", file=sys.stderr)
    print(f"check_recorded: {len(recorded)} recorded files, {len(shipped)} shipped models, "
          f"{sum(len(v) for v in variants.values())} variants; {len(problems)} problems",
          file=sys.stderr)
    sys.exit(1 if problems else 0)


if __name__ == "__main__":
    main()
