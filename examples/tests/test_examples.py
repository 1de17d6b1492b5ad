"""The examples run: the Dask example on a 2-worker LocalCluster equals a single-process run."""

import importlib.util
import os
import pathlib

import pytest

import mot3d

EXAMPLES = pathlib.Path(__file__).resolve().parents[1]


def load(name):
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_dask_example_equals_a_single_process_run(data_dir, tmp_path):
    pytest.importorskip("dask.distributed")
    from dask.distributed import Client, LocalCluster

    dask_track = load("dask_track")
    # A few sequences of two classes, linked into one folder per class.
    names = ["0000", "0003", "0006", "0010"]
    dirs = []
    for cls in ("Car", "Pedestrian"):
        d = tmp_path / cls
        d.mkdir()
        for n in names:
            os.symlink(data_dir / f"kitti/detection/pointrcnn_{cls}_val/{n}.txt", d / f"{n}.txt")
        dirs.append(d)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster, \
            Client(cluster) as client:
        assert len(client.scheduler_info()["workers"]) == 2
        got = dask_track.track_on_cluster(client, dirs, tmp_path / "dask", classes=["Car", "Pedestrian"])
    assert got == names
    mot3d.track_sequences(dirs, tmp_path / "single", classes=["Car", "Pedestrian"])
    for n in names:
        a = (tmp_path / "dask/data" / f"{n}.txt").read_text()
        b = (tmp_path / "single/data" / f"{n}.txt").read_text()
        assert a == b, n
        assert a  # not trivially empty


def test_bev_example_draws_a_png(data_dir, tmp_path):
    pytest.importorskip("matplotlib")
    bev = load("track_kitti_bev")
    out = tmp_path / "bev.png"
    bev.main([str(data_dir / "kitti/detection/pointrcnn_Car_val/0006.txt"), "--out", str(out)])
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
