"""Shared pytest fixtures for python/tests and examples/tests: where the real data and the CLI are."""

import os
import pathlib

import pytest


def _data_dir():
    for key in ("MOT3D_DATA", "MOT3D_DEFAULT_DATA"):
        value = os.environ.get(key)
        if value and (pathlib.Path(value) / "kitti").is_dir():
            return pathlib.Path(value)
    return None


@pytest.fixture(scope="session")
def data_dir():
    d = _data_dir()
    if d is None:
        if os.environ.get("CI") == "true":
            pytest.fail("shared data missing (set MOT3D_DATA); CI needs it")
        pytest.skip("shared data not found: set MOT3D_DATA to ../shared/data")
    return d


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("MOT3D_CLI")
    if not path or not os.path.exists(path):
        pytest.skip("mot3d CLI not built (MOT3D_CLI)")
    return path
