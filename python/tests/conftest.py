"""Paths the tests need: the CLI to compare with and the source tree's data (CTest sets
OBSPACE_CLI and OBSPACE_SOURCE; run by hand, they default to the build tree beside the package)."""

import os
import pathlib

import pytest

import obspace

HERE = pathlib.Path(__file__).resolve().parent
SOURCE = pathlib.Path(os.environ.get("OBSPACE_SOURCE", HERE.parent.parent))
CLI = os.environ.get(
    "OBSPACE_CLI", str(pathlib.Path(obspace.__file__).resolve().parent.parent.parent / "bin" / "obspace"))


@pytest.fixture
def cli():
    assert os.access(CLI, os.X_OK), "the obspace CLI is not at " + CLI + " (set OBSPACE_CLI)"
    return CLI


@pytest.fixture
def source():
    return SOURCE


@pytest.fixture
def sensor_samples():
    return obspace.families.sample("sensor", instance_seed=3, n=100, seed=1)
