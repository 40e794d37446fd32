"""Scene (the CLI's report as a dict), models(), the GIL released during long calls, no leaks."""

import gc
import json
import subprocess
import sys
import threading
import time
import tracemalloc

import numpy as np
import pytest

import obspace

TIMING = {"plan_ms_mean", "validity_checks_per_s", "motion_checks_per_s", "spaces_s",
          "replan_ms_p50", "replan_ms_p99", "replan_ms_max", "replan_ms"}


def rows_without_timing(report):
    return [{k: v for k, v in r.items() if k not in TIMING} for r in report["rows"]]


def test_scene_plan_equals_the_clis_report(cli, source, tmp_path):
    path = source / "tests" / "data" / "scene_small.yaml"
    scene = obspace.Scene.load(path)
    assert scene.obstacle_count > 0 and scene.path == str(path)
    mine = scene.plan(["bb", "nn"], repetitions=1, episodes=5, seed=3)
    out = tmp_path / "plan.json"
    subprocess.run([cli, "plan", "--scene", str(path), "--methods", "bb,nn", "--repetitions", "1",
                    "--episodes", "5", "--seed", "3", "--json", str(out)], check=True,
                   capture_output=True)
    theirs = json.loads(out.read_text())
    assert rows_without_timing(mine) == rows_without_timing(theirs)
    for key in ("scene", "alpha", "planner", "budget", "seed", "space_time", "ego_model"):
        assert mine[key] == theirs[key], key
    assert mine["provenance"]["generators"] == theirs["provenance"]["generators"]
    assert mine["provenance"]["command"].startswith("python: obspace.Scene.load(")
    assert mine["rows"][0]["runs"] == 1


def test_ompl_output_goes_to_stderr_when_asked(source):
    code = """
import obspace
obspace.configure_ompl_output("info")
obspace.Scene.load(%r).plan(["bb"], repetitions=1, episodes=1)
""" % str(source / "tests" / "data" / "scene_small.yaml")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stdout == "", r.stdout[:300]
    assert "ompl: Beginning benchmark" in r.stderr  # an INFO line, as the CLI words them
    with pytest.raises(ValueError, match="level"):
        obspace.configure_ompl_output("loud")


def test_scene_errors(tmp_path, source):
    with pytest.raises(FileNotFoundError, match="scene file not found"):
        obspace.Scene.load(tmp_path / "none.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nobstacles: [\n")
    with pytest.raises(ValueError, match="bad.yaml"):
        obspace.Scene.load(bad)
    scene = obspace.Scene.load(source / "tests" / "data" / "scene_small.yaml")
    with pytest.raises(ValueError, match="nope"):
        scene.plan(["nope"], repetitions=1, episodes=1)
    with pytest.raises(ValueError, match="not one of the methods"):
        scene.plan(["bb"], repetitions=1, episodes=1, options={"ilp": {"grid": 64}})


def test_models_lists_the_shipped_models():
    m = obspace.models()
    assert m["search_path"] and len(m["shipped"]) == 6
    assert all(p is not None for p in m["shipped"].values()), m["shipped"]
    assert m["identities"]["sensor_family.obsnn"]["method"] == "nn"
    assert "nn" in obspace.methods()


@pytest.mark.parametrize("method,options", [("ilp", {}), ("nn", {"family": "sensor"})])
def test_long_calls_release_the_gil(method, options, sensor_samples):
    sets = [sensor_samples + k for k in range(400 if method == "ilp" else 3000)]
    obspace.generate_batch(sets[:2], 0.9, method, **options)  # load what it needs first
    started, done, took = threading.Event(), threading.Event(), []

    def work():
        started.set()
        t = time.perf_counter()
        obspace.generate_batch(sets, 0.9, method, **options)
        took.append(time.perf_counter() - t)
        done.set()

    worker = threading.Thread(target=work)
    worker.start()
    started.wait()
    ticks = 0
    while not done.is_set():
        ticks += 1
    worker.join()
    # with the GIL held for the whole batch this thread would get no turn until it ended
    assert took[0] > 0.05, "the batch is too short to tell"
    assert ticks > 20000 * took[0], (ticks, took[0])


def test_no_leak_over_ten_thousand_calls(sensor_samples):
    field = obspace.Field([obspace.generate(sensor_samples, 0.9, "ilp")], 1.0)
    points = sensor_samples[:20]

    def calls(n):
        for _ in range(n):
            space = obspace.generate(sensor_samples, 0.9, "gauss")
            space.parts, space.identity, space.contains(points), space.distance(points)
            field.is_free(points), field.segments_free(points, points[::-1])

    calls(200)
    gc.collect()
    tracemalloc.start()
    before = tracemalloc.take_snapshot()
    calls(10000)
    gc.collect()
    after = tracemalloc.take_snapshot()
    tracemalloc.stop()
    grown = sum(d.size_diff for d in after.compare_to(before, "filename"))
    assert grown < 64 * 1024, "Python objects grew by %d bytes over 10,000 calls" % grown


def test_the_api_reference_is_generated_from_these_docstrings(source):
    import subprocess
    import sys
    r = subprocess.run([sys.executable, str(source / "scripts" / "python_api.py"), "--check"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr + r.stdout
