"""The Waymo Open Dataset readers from Python: the synthetic reference set's counts, a round trip, and the
same refusals as the C++ readers."""

import os
import pathlib

import numpy as np
import pytest

import mot3d

DATA = pathlib.Path(os.environ.get("MOT3D_DATA", os.environ.get("MOT3D_DEFAULT_DATA", "../shared/data")))
SYNTH = DATA / "reference" / "waymo_synth"


@pytest.mark.skipif(not SYNTH.is_dir(), reason="shared data not found")
def test_the_synthetic_reference_set_has_its_readmes_counts():
    gt = mot3d.read_waymo_objects(SYNTH / "gt.bin")
    assert gt["boxes"].shape == (4938, 7)
    assert np.bincount(gt["type"], minlength=5).tolist() == [40, 2933, 908, 448, 609]
    assert int((gt["tracking_difficulty"] == 2).sum()) == 975
    assert len(set(gt["context_name"])) == 6
    pred = mot3d.read_waymo_objects(SYNTH / "pred.bin")
    assert len(pred["id"]) == 4747
    assert int(pred["overlap_with_nlz"].sum()) == 76
    assert int((pred["score"] == 0.0).sum()) == 13


def test_written_objects_read_back(tmp_path):
    boxes = np.array([[1.0, 2.0, 0.5, 4.5, 1.9, 1.6, 0.1], [-20.0, 3.0, 0.9, 0.8, 0.7, 1.8, -1.0]])
    mot3d.write_waymo_objects(tmp_path / "o.bin", ["c", "c"], [10, 20], boxes, [1, 2], ["a", "b"],
                              score=[0.5, 1.0], overlap_with_nlz=[False, True], tracking_difficulty=[1, 2])
    back = mot3d.read_waymo_objects(tmp_path / "o.bin")
    np.testing.assert_array_equal(back["boxes"], boxes)
    assert back["timestamp_micros"].tolist() == [10, 20]
    assert back["type"].tolist() == [1, 2]
    assert back["id"] == ["a", "b"]
    assert back["score"].tolist() == [0.5, 1.0]
    assert back["overlap_with_nlz"].tolist() == [False, True]
    assert back["tracking_difficulty"].tolist() == [1, 2]


@pytest.mark.skipif(not SYNTH.is_dir(), reason="shared data not found")
def test_what_is_read_writes_back_to_the_same_bytes(tmp_path):
    # Every column read_waymo_objects returns is one write_waymo_objects takes: the ground truth's
    # difficulty levels and lidar point counts included.
    for name in ("gt.bin", "pred.bin"):
        columns = mot3d.read_waymo_objects(SYNTH / name)
        mot3d.write_waymo_objects(tmp_path / name, **columns)
        back = mot3d.read_waymo_objects(tmp_path / name)
        assert back.keys() == columns.keys()
        for key, value in columns.items():
            np.testing.assert_array_equal(np.asarray(back[key]), np.asarray(value), err_msg=f"{name} {key}")
    gt = mot3d.read_waymo_objects(tmp_path / "gt.bin")
    assert int((gt["num_lidar_points"] > 0).sum()) > 0
    assert int((gt["detection_difficulty"] > 0).sum()) > 0


def test_bad_boxes_and_files_are_refused(tmp_path):
    boxes = np.array([[1.0, 2.0, 0.5, 4.5, 0.0, 1.6, 0.1]])  # width 0
    with pytest.raises(mot3d.ParseError, match="box 0: width is 0"):
        mot3d.write_waymo_objects(tmp_path / "o.bin", ["c"], [10], boxes, [1], ["a"])
    assert not (tmp_path / "o.bin").exists()
    with pytest.raises(ValueError, match=r"boxes must have shape \(N, 7\)"):
        mot3d.write_waymo_objects(tmp_path / "o.bin", ["c"], [10], np.zeros((1, 6)), [1], ["a"])
    (tmp_path / "bad.bin").write_bytes(b"\xff\xff\xff")
    with pytest.raises(mot3d.ParseError, match="not a serialized waymo.open_dataset.Objects") as e:
        mot3d.read_waymo_objects(tmp_path / "bad.bin")
    assert e.value.file.endswith("bad.bin")
    (tmp_path / "seg.tfrecord").write_bytes(b"short")
    with pytest.raises(mot3d.ParseError, match="record 0 at byte 0: truncated"):
        mot3d.convert_waymo(tmp_path / "seg.tfrecord", tmp_path / "gt.bin")
    assert not (tmp_path / "gt.bin").exists()


@pytest.mark.skipif(not SYNTH.is_dir(), reason="shared data not found")
def test_evaluate_waymo_prints_the_official_tools_lines():
    result = mot3d.evaluate_waymo(SYNTH / "gt.bin", SYNTH / "pred.bin")
    assert result["printout"] == (SYNTH / "official_metrics.txt").read_text()
    first = result["breakdowns"][0]
    assert first["name"] == "OBJECT_TYPE_TYPE_VEHICLE_LEVEL_1"
    assert first["counts"]["gt"] == 2686  # the official library's count at its cutoff, 0.47
    assert [t["type"] for t in result["hota_idf1"]] == ["TYPE_VEHICLE", "TYPE_PEDESTRIAN", "TYPE_SIGN",
                                                        "TYPE_CYCLIST"]
    assert 0.0 < result["hota_idf1"][0]["HOTA"] < 1.0
    with pytest.raises(ValueError):
        mot3d.evaluate_waymo(SYNTH / "gt.bin", SYNTH / "pred.bin", compat="nuscenes-devkit")


def test_track_waymo_follows_a_parked_car_from_a_driving_ego(tmp_path):
    n = 6
    boxes = np.array([[30.0 - k, 4.0, 0.8, 4.5, 1.9, 1.6, 0.1] for k in range(n)])
    times = [1000 + 100000 * k for k in range(n)]
    mot3d.write_waymo_objects(tmp_path / "d.bin", ["drive"] * n, times, boxes, [1] * n, [""] * n,
                              score=[0.9] * n)
    (tmp_path / "poses").mkdir()
    (tmp_path / "poses" / "drive.txt").write_text(
        "".join(f"{t} 1 0 0 {k} 0 1 0 0 0 0 1 0\n" for k, t in enumerate(times)))
    summary = mot3d.track_waymo(tmp_path / "d.bin", tmp_path / "t.bin", poses=tmp_path / "poses")
    assert summary["preset"] == "waymo"
    tracks = mot3d.read_waymo_objects(tmp_path / "t.bin")
    assert len(set(tracks["id"])) == 1
    np.testing.assert_allclose(tracks["boxes"][:, 0], boxes[:, 0], atol=1e-6)
    with pytest.raises(mot3d.ParseError):
        mot3d.track_waymo(tmp_path / "d.bin", tmp_path / "t2.bin", poses=tmp_path)  # no drive.txt there
