"""generate, generate_batch and Space: results, determinism, equality with the CLI, bad input."""

import json
import subprocess
import sys

import numpy as np
import pytest

import obspace

CLASSICAL = ["bb", "ilp", "expert", "optimal", "gauss", "tolerance", "hotelling", "multi"]


def write_csv(path, points):
    """The samples as the CLI reads them: an x,y header, then round-trip rows."""
    np.savetxt(path, points, delimiter=",", header="x,y", comments="", fmt="%.17g")
    return path


def cli_space(cli, tmp_path, samples, alpha, method, *flags):
    csv = write_csv(tmp_path / "samples.csv", samples)
    out = tmp_path / "space.json"
    subprocess.run([cli, "generate", "--method", method, "--alpha", str(alpha), "--input", str(csv),
                    "--json", str(out), *flags], check=True, capture_output=True)
    return json.loads(out.read_text())


def cli_error(cli, *args):
    r = subprocess.run([cli, *args], capture_output=True, text=True)
    assert r.returncode != 0
    line = r.stderr.strip().splitlines()[-1]
    assert line.startswith("obspace: error: "), line
    return line[len("obspace: error: "):]


@pytest.mark.parametrize("method", CLASSICAL)
def test_every_classical_method_makes_a_space_that_holds_its_samples(method, sensor_samples):
    space = obspace.generate(sensor_samples, 0.9, method=method)
    assert space.method == method and space.alpha == 0.9 and space.samples == 100
    assert space.area > 0 and len(space) == len(space.parts) >= 1
    for part in space.parts:
        assert part.ndim == 2 and part.shape[1] == 2 and part.shape[0] >= 3
    assert 0.5 < space.coverage(sensor_samples) <= 1.0
    assert space.identity["method"] == method
    again = obspace.generate(sensor_samples, 0.9, method=method)
    for a, b in zip(space.parts, again.parts):
        np.testing.assert_array_equal(a, b)


def test_options_reach_the_method_and_change_the_space(sensor_samples):
    wide = obspace.generate(sensor_samples, 0.9, "ilp", bandwidth_scale=2.0)
    plain = obspace.generate(sensor_samples, 0.9, "ilp")
    assert wide.identity["bandwidth_scale"] == "2" and plain.identity["bandwidth_scale"] == "1"
    assert wide.area > plain.area
    assert "grid" in obspace.method_options("ilp")


@pytest.mark.parametrize("method,flags", [("ilp", ()), ("bb", ()), ("multi", ()),
                                          ("nn", ("--family", "sensor"))])
def test_spaces_equal_the_clis(method, flags, cli, tmp_path, sensor_samples):
    options = {"family": "sensor"} if method == "nn" else {}
    if method == "nn":
        obspace.configure_torch(1)  # the CLI's setting: then nn's spaces are equal bit for bit
    mine = obspace.generate(sensor_samples, 0.8, method, **options)
    theirs = cli_space(cli, tmp_path, sensor_samples, 0.8, method, *flags)
    parts = [np.array(p["vertices"] if isinstance(p, dict) else p) for p in theirs["parts"]] \
        if "parts" in theirs else [np.array(theirs["vertices"])]
    assert len(parts) == len(mine.parts)
    for a, b in zip(mine.parts, parts):
        np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-9)
    assert theirs["identity"] == mine.identity


def test_contains_and_distance_are_vectorised_and_match_one_point_at_a_time(sensor_samples):
    space = obspace.generate(sensor_samples, 0.9, "ilp")
    rng = np.random.default_rng(4)
    lo, hi = sensor_samples.min(0) - 5, sensor_samples.max(0) + 5
    points = rng.uniform(lo, hi, size=(500, 2))
    inside, dist = space.contains(points), space.distance(points)
    assert inside.dtype == bool and inside.shape == (500,) and dist.shape == (500,)
    assert 0 < inside.sum() < 500
    for p, i, d in zip(points[:50], inside[:50], dist[:50]):
        assert space.contains(p) == i and space.distance(p) == d
    assert np.all(dist[inside] == 0) and np.all(dist[~inside] > 0)


def test_generate_batch_equals_one_call_each(sensor_samples):
    other = obspace.families.sample("sensor", instance_seed=8, n=60, seed=2)
    sets, alphas = [sensor_samples, other, sensor_samples], [0.8, 0.9, 0.9]
    batch = obspace.generate_batch(sets, alphas, "ilp")
    for s, a, space in zip(sets, alphas, batch):
        one = obspace.generate(s, a, "ilp")
        assert space.alpha == a and space.samples == len(s)
        np.testing.assert_array_equal(space.parts[0], one.parts[0])
    # nn batches one forward pass per set size and alpha: equal to a few ulps, not bit for bit
    nn = obspace.generate_batch(sets, 0.9, "nn", family="sensor")
    for s, space in zip(sets, nn):
        np.testing.assert_allclose(space.area, obspace.generate(s, 0.9, "nn", family="sensor").area,
                                   rtol=1e-6)
    with pytest.raises(ValueError, match="alphas: 2 given for 3 sample sets"):
        obspace.generate_batch(sets, [0.8, 0.9], "ilp")


BAD_SAMPLES = {
    "nan": lambda s: np.where(np.arange(len(s))[:, None] == 7, np.nan, s),
    "inf": lambda s: np.where(np.arange(len(s))[:, None] == 3, np.inf, s),
    "too few": lambda s: s[:5],
    "identical": lambda s: np.tile(s[:1], (50, 1)),
    "collinear": lambda s: np.column_stack([s[:, 0], 2 * s[:, 0] + 1]),
    "wrong shape": lambda s: s[:, :1],
    "three columns": lambda s: np.column_stack([s, s[:, 0]]),
    "one dimension": lambda s: s[:, 0],
}


@pytest.mark.parametrize("case", sorted(BAD_SAMPLES))
def test_bad_samples_are_value_errors(case, sensor_samples):
    with pytest.raises(ValueError):
        obspace.generate(BAD_SAMPLES[case](sensor_samples), 0.9, "ilp")


@pytest.mark.parametrize("alpha", [0.0, 1.0, 1.5, -0.1, float("nan"), float("inf")])
def test_alpha_outside_the_open_interval_is_a_value_error(alpha, sensor_samples):
    with pytest.raises(ValueError, match="alpha"):
        obspace.generate(sensor_samples, alpha, "ilp")


def test_unknown_method_and_option_are_value_errors_with_the_clis_message(cli, tmp_path,
                                                                          sensor_samples):
    csv = write_csv(tmp_path / "s.csv", sensor_samples)
    with pytest.raises(ValueError) as e:
        obspace.generate(sensor_samples, 0.9, "nope")
    assert str(e.value) == cli_error(cli, "generate", "--method", "nope", "--alpha", "0.9",
                                     "--input", str(csv))
    with pytest.raises(ValueError) as e:
        obspace.generate(sensor_samples, 0.9, "ilp", grid=3)
    assert str(e.value) == cli_error(cli, "generate", "--method", "ilp", "--grid", "3",
                                     "--alpha", "0.9", "--input", str(csv))
    with pytest.raises(ValueError, match="does not read the option 'colour'"):
        obspace.generate(sensor_samples, 0.9, "ilp", colour="red")


def test_collinear_samples_give_the_clis_message(cli, tmp_path, sensor_samples):
    line = np.column_stack([sensor_samples[:, 0], 3 * sensor_samples[:, 0]])
    csv = write_csv(tmp_path / "line.csv", line)
    with pytest.raises(ValueError) as e:
        obspace.generate(line, 0.9, "bb")
    assert str(e.value) == cli_error(cli, "generate", "--method", "bb", "--alpha", "0.9",
                                     "--input", str(csv))


def test_missing_and_corrupt_models(tmp_path, sensor_samples):
    with pytest.raises(FileNotFoundError, match="model file not found"):
        obspace.generate(sensor_samples, 0.9, "nn", model=str(tmp_path / "none.obsnn"))
    corrupt = tmp_path / "corrupt.obsnn"
    corrupt.write_bytes(b"OBSNN\x00 not a model at all" * 10)
    with pytest.raises(ValueError):
        obspace.generate(sensor_samples, 0.9, "nn", model=str(corrupt))


def test_a_paper_model_refuses_another_obstacle(sensor_samples):
    # the fit check: a model of one motion obstacle on a sensor obstacle is refused, not wrong
    with pytest.raises(ValueError):
        obspace.generate(sensor_samples * 50 + 3000, 0.9, "nn", family="motion", protocol="paper")


def test_bad_query_points_are_value_errors(sensor_samples):
    space = obspace.generate(sensor_samples, 0.9, "gauss")
    with pytest.raises(ValueError, match="row 1 has a NaN"):
        space.contains(np.array([[0.0, 0.0], [np.nan, 1.0]]))
    with pytest.raises(ValueError, match=r"expected an \(n, 2\) array"):
        space.distance(np.zeros((4, 3)))
    with pytest.raises(ValueError, match="factor"):
        space.scaled(0.0)


def test_import_loads_no_libtorch_until_nn_is_asked_for():
    code = """
import obspace
maps = lambda: open('/proc/self/maps').read()
s = obspace.families.sample('motion', 1, 100, 1)
obspace.generate(s, 0.9, 'ilp'); obspace.Field([obspace.generate(s, 0.9, 'bb')], 1.0)
assert 'libtorch' not in maps(), 'LibTorch loaded before nn'
obspace.generate(s, 0.9, 'nn', family='motion')
assert 'libtorch' in maps(), 'nn ran without LibTorch?'
print('ok')
"""
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "ok", r.stderr


def test_help_reads_well():
    for f in (obspace.generate, obspace.generate_batch, obspace.certify, obspace.models,
              obspace.families.sample, obspace.Scene.plan, obspace.Field.is_free,
              obspace.Space.contains, obspace.Certificate.apply):
        assert f.__doc__ and len(f.__doc__.strip()) > 40, f
