#!/usr/bin/env python3
"""The Python binding's costs against the C++ calls it makes (issue 28's targets):

- generate(): the per-call overhead, median Python time of one call less the median C++ time of
  the same generateSpace call (obspace._core._cxx_generate_ns), for a fast method (gauss, the
  overhead dominates) and ilp;
- Field.is_free and Field.segments_free over 10,000 points: the per-point cost from Python
  against the C++ loop over the same points (_cxx_field_ns), at 20 and at 2,000 obstacles
  (random spaces of a fixed size in a world scaled to keep the density).

Usage: PYTHONPATH=build/python /usr/bin/python3 python/bench/bench_python.py --json OUT.json
Run with the machine otherwise idle.
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np

import obspace


def median_call_ns(f, reps):
    times = []
    for _ in range(reps):
        t = time.perf_counter_ns()
        f()
        times.append(time.perf_counter_ns() - t)
    return statistics.median(times)


def generate_overhead(method, reps):
    samples = obspace.families.sample("sensor", instance_seed=3, n=100, seed=1)
    obspace.generate(samples, 0.9, method)  # warm up
    py_ns = median_call_ns(lambda: obspace.generate(samples, 0.9, method), reps)
    cxx_ns = obspace._core._cxx_generate_ns(samples, 0.9, method, {}, reps)
    return {"method": method, "identity": obspace.generate(samples, 0.9, method).identity,
            "calls": reps, "python_ns_median": py_ns,
            "cxx_ns_median": cxx_ns, "overhead_ns": py_ns - cxx_ns}


def random_field(count, seed):
    # obspace_bench's density: about one 20 m part per 100 m x 100 m
    rng = np.random.default_rng(seed)
    side = 100.0 * np.sqrt(count)
    spaces = [obspace.generate(c + rng.normal(0, 4.0, size=(30, 2)), 0.9, "gauss")
              for c in rng.uniform(0, side, size=(count, 2))]
    return obspace.Field(spaces, 2.0), side


def field_costs(count, points, reps):
    field, side = random_field(count, 7)
    rng = np.random.default_rng(11)
    a = rng.uniform(0, side, size=(points, 2))
    b = a + rng.normal(0, 30.0, size=a.shape)
    free_py = median_call_ns(lambda: field.is_free(a), reps) / points
    seg_py = median_call_ns(lambda: field.segments_free(a, b), reps) / points
    free_cxx, seg_cxx, _ = obspace._core._cxx_field_ns(field, a, b, reps)
    return {"obstacles": count, "points": points, "free_share": float(field.is_free(a).mean()),
            "is_free_python_ns": free_py, "is_free_cxx_ns": free_cxx,
            "is_free_ratio": free_py / free_cxx,
            "segments_free_python_ns": seg_py, "segments_free_cxx_ns": seg_cxx,
            "segments_free_ratio": seg_py / seg_cxx}


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--json", required=True, help="write the results to FILE")
    p.add_argument("--calls", type=int, default=20000, help="generate calls per method")
    p.add_argument("--points", type=int, default=10000, help="query points per field call")
    p.add_argument("--reps", type=int, default=31, help="repetitions of each field call")
    args = p.parse_args()
    gen = []
    for method in ("gauss", "ilp"):
        print("bench_python: generate", method, file=sys.stderr)
        gen.append(generate_overhead(method, args.calls if method == "gauss" else args.calls // 20))
    fields = []
    for count in (20, 2000):
        print("bench_python: field of", count, file=sys.stderr)
        fields.append(field_costs(count, args.points, args.reps))
    out = {
        "generate": gen,
        "field": fields,
        "targets": {"generate_overhead_ns_max": 5000, "field_ratio_max": 1.2},
        "provenance": {"obspace_version": obspace.__version__, "revision": obspace._core.revision,
                       "dirty": obspace._core.revision_dirty,
                       "command": " ".join(["python/bench/bench_python.py"] + sys.argv[1:]),
                       "seeds": {"instance_seed": 3, "seed": 1, "field_seed": 7,
                                 "points_seed": 11},
                       "generators": [g["identity"] for g in gen],
                       "models": [],
                       "python": sys.version.split()[0], "numpy": np.__version__},
    }
    with open(args.json, "w") as f:
        json.dump(out, f, indent=2)
        f.write("\n")
    for g in gen:
        print("generate %-6s python %8.0f ns  C++ %8.0f ns  overhead %6.0f ns" % (
            g["method"], g["python_ns_median"], g["cxx_ns_median"], g["overhead_ns"]))
    for r in fields:
        print("field %5d  is_free %6.1f / %6.1f ns (%.2fx)  segments_free %6.1f / %6.1f ns (%.2fx)" % (
            r["obstacles"], r["is_free_python_ns"], r["is_free_cxx_ns"], r["is_free_ratio"],
            r["segments_free_python_ns"], r["segments_free_cxx_ns"], r["segments_free_ratio"]))


if __name__ == "__main__":
    main()
