"""certify and Certificate (equal to the CLI's, refused on a mismatch), Field against brute force."""

import json
import subprocess

import numpy as np
import pytest

import obspace

SMALL = dict(rule="marginal", delta=0.1, calibration=20, truth=2000, seed=5)


@pytest.fixture(scope="module")
def bb_cert():
    return obspace.certify("bb", "sensor", alphas=(0.8, 0.9), **SMALL)


def test_certify_equals_the_clis_certificate(bb_cert, cli, tmp_path):
    out = tmp_path / "cert.json"
    subprocess.run([cli, "certify", "--method", "bb:100", "--family", "sensor", "--alphas", "0.8,0.9",
                    "--rule", "marginal", "--delta", "0.1", "--calibration-instances", "20",
                    "--truth", "2000", "--seed", "5", "--out", str(out)], check=True,
                   capture_output=True)
    theirs = obspace.Certificate.load(out)
    assert theirs.scales == bb_cert.scales and theirs.identity == bb_cert.identity
    assert bb_cert.family == "sensor" and bb_cert.samples == 100 and bb_cert.method == "bb"
    assert bb_cert.rule == "marginal" and bb_cert.calibration_instances == 20
    assert all(s > 0 for s in bb_cert.scales[0]) and "0.9" in bb_cert.guarantee


def test_a_certificate_scales_its_own_spaces_and_refuses_others(bb_cert, tmp_path, sensor_samples):
    path = tmp_path / "bb.cert.json"
    bb_cert.save(path)
    cert = obspace.Certificate.load(path)
    assert json.loads(cert.to_json())["identity"] == bb_cert.identity
    space = obspace.generate(sensor_samples, 0.9, "bb")
    scaled = cert.apply(space, family="sensor")
    s = cert.scale(0.9)
    assert scaled.certified_scale == s
    np.testing.assert_allclose(scaled.area, space.area * s * s, rtol=1e-9)
    with pytest.raises(ValueError, match="already scaled"):
        cert.apply(scaled)
    with pytest.raises(ValueError, match="method"):
        cert.apply(obspace.generate(sensor_samples, 0.9, "ilp"))
    with pytest.raises(ValueError):  # another bb: options change the identity
        cert.apply(obspace.generate(sensor_samples, 0.9, "bb", grid=64))
    with pytest.raises(ValueError):  # certified for 100 samples
        cert.apply(obspace.generate(sensor_samples[:60], 0.9, "bb"))
    with pytest.raises(ValueError):  # not certified at 0.95
        cert.apply(obspace.generate(sensor_samples, 0.95, "bb"))
    with pytest.raises(ValueError, match="family"):
        cert.apply(space, family="motion")
    with pytest.raises(ValueError, match="does not move"):
        cert.apply(space, lead_time=3.0)


def test_certificate_files_that_are_missing_or_corrupt(tmp_path):
    with pytest.raises(FileNotFoundError):
        obspace.Certificate.load(tmp_path / "none.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"family": "sensor"')
    with pytest.raises(ValueError):
        obspace.Certificate.load(bad)


@pytest.mark.parametrize("kwargs,match", [
    (dict(alphas=(1.2,)), "alpha"), (dict(delta=0.0), "delta"), (dict(rule="sometimes"), "rule"),
    (dict(samples=3), "samples"), (dict(grid=2), "grid"), (dict(colour="red"), "colour"),
])
def test_certify_refuses_bad_input(kwargs, match):
    args = dict(SMALL, **kwargs)
    with pytest.raises(ValueError, match=match):
        obspace.certify("bb", "sensor", **args)
    with pytest.raises(ValueError, match="family"):
        obspace.certify("bb", "asteroids", **SMALL)


def random_field(count, seed, radius=1.0):
    rng = np.random.default_rng(seed)
    spaces = [obspace.generate(c + rng.normal(0, rng.uniform(1, 3), size=(30, 2)), 0.9, "gauss")
              for c in rng.uniform(0, 200, size=(count, 2))]
    return obspace.Field(spaces, radius), spaces


def test_field_queries_equal_brute_force_over_the_spaces():
    field, spaces = random_field(40, 3)
    assert field.part_count == 40 and field.radius == 1.0 and field.memory_bytes > 0
    rng = np.random.default_rng(9)
    points = rng.uniform(-10, 210, size=(2000, 2))
    nearest = np.min([s.distance(points) for s in spaces], axis=0)
    free, clear = field.is_free(points), field.clearance(points)
    assert free.dtype == bool and 0 < free.sum() < len(points)
    np.testing.assert_array_equal(free, nearest > 1.0)
    outside = nearest > 0
    np.testing.assert_allclose(clear[outside], nearest[outside] - 1.0, atol=1e-9)
    assert np.all(clear[~outside] <= -1.0 + 1e-9)
    # segments: free ones keep every point along them clear; blocked ones come within the
    # radius somewhere (to the sampling's resolution)
    a = points[:300]
    b = a + rng.normal(0, 15, size=a.shape)
    seg = field.segments_free(a, b)
    assert 0 < seg.sum() < len(seg)
    t = np.linspace(0, 1, 400)[:, None]
    for i in range(len(a)):
        along = a[i] + t * (b[i] - a[i])
        d = np.min([s.distance(along) for s in spaces], axis=0).min()
        step = np.linalg.norm(b[i] - a[i]) / 399
        if seg[i]:
            assert d > 1.0
        else:
            assert d <= 1.0 + step
    assert field.segments_free(a[0], b[0]) == seg[0]


def test_field_accepts_polygons_and_refuses_bad_input(sensor_samples):
    square = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], dtype=float)
    field = obspace.Field([square], 0.5)
    assert list(field.is_free(np.array([[2, 2], [5, 2], [4.4, 2]]))) == [False, True, False]
    with pytest.raises(ValueError, match="radius"):
        obspace.Field([square], 0.0)
    with pytest.raises(ValueError, match="at least one"):
        obspace.Field([], 1.0)
    with pytest.raises(ValueError, match=r"spaces\[0\]"):
        obspace.Field([square[::-1]], 1.0)  # clockwise
    with pytest.raises(ValueError, match="one end per start"):
        field.segments_free(square, square[:2])
    with pytest.raises(ValueError, match="NaN"):
        field.is_free(np.array([[np.nan, 0.0]]))


def test_families_sample_equals_the_clis(cli, tmp_path):
    out = tmp_path / "s.csv"
    subprocess.run([cli, "sample", "--family", "behavior", "--instance-seed", "12", "--seed", "4",
                    "--n", "300", "--out", str(out)], check=True, capture_output=True)
    theirs = np.loadtxt(out, delimiter=",", skiprows=1)
    mine = obspace.families.sample("behavior", instance_seed=12, n=300, seed=4)
    np.testing.assert_array_equal(mine, theirs)
    assert obspace.families.names() == ["behavior", "motion", "sensor"]
    assert isinstance(obspace.families.describe("motion", 2), dict)
    later = obspace.families.sample("motion", instance_seed=2, n=50, seed=1, t=20.0)
    assert later.shape == (50, 2)
    with pytest.raises(ValueError, match="family"):
        obspace.families.sample("asteroids", 1, 10)
