"""The Python module's contracts: thread safety, info rows, one validation rule with the CLI, argument
forms and ranges, and the same run summary as `mot3d track --json`."""

import json
import subprocess
import threading

import numpy as np
import pytest

import mot3d


def car(x=0.0, z=10.0, yaw=0.0):
    return [1.5, 1.8, 4.0, x, 1.6, z, yaw]  # h, w, l, x, y, z, rot_y


def test_one_tracker_shared_by_many_threads(data_dir):
    """Threads hammering one tracker (updates, reads of tracks, resets) must neither crash nor race: each
    update sees a consistent tracker. Calls take turns on the tracker's lock."""
    dets = np.loadtxt(data_dir / "kitti/detection/pointrcnn_Car_val/0001.txt", delimiter=",", ndmin=2)
    frames = [dets[dets[:, 0] == f] for f in range(int(dets[:, 0].max()) + 1)]
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    errors = []

    def updater(seed):
        rng = np.random.default_rng(seed)
        try:
            for _ in range(300):
                sel = frames[int(rng.integers(len(frames)))]
                r = t.update(sel[:, 7:14], scores=sel[:, 6], info=sel[:, 2:6])
                assert r.boxes.shape == (len(r), 7) and r.info.shape == (len(r), 4)
                assert np.all(r.ids > 0)
        except Exception as e:  # noqa: BLE001 - reported below
            errors.append(repr(e))

    def reader():
        try:
            for _ in range(300):
                for tr in t.tracks:
                    assert tr["state"].shape == (10,) and tr["covariance"].shape == (10, 10)
                _ = t.frame_count, t.next_id, t.config
        except Exception as e:  # noqa: BLE001
            errors.append(repr(e))

    def resetter():
        try:
            for _ in range(20):
                t.reset()
        except Exception as e:  # noqa: BLE001
            errors.append(repr(e))

    threads = [threading.Thread(target=updater, args=(k,)) for k in range(4)]
    threads += [threading.Thread(target=reader) for _ in range(2)] + [threading.Thread(target=resetter)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=120)
        assert not th.is_alive(), "a thread hung: the tracker's lock deadlocked"
    assert errors == []


def test_info_is_the_row_of_the_last_matched_detection_or_nan():
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    b = np.array([car()])
    assert t.update(b, scores=[0.5], info=[[111.0]]).info.tolist() == [[111.0]]
    r = t.update(b, scores=[0.7])  # matched again, but this frame gave no info: not the stale 111
    assert len(r) == 1 and np.isnan(r.info[0, 0])
    assert t.update(b, info=[[222.0]]).info.tolist() == [[222.0]]
    with pytest.raises(ValueError, match="keep its 1 columns"):
        t.update(b, info=[[1.0, 2.0]])


def test_one_box_rule_with_the_readers():
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    zero = car()
    zero[2] = 0.0  # l = 0: the CLI's reader refuses it, so does the tracker
    with pytest.raises(ValueError, match=r"boxes row 1: l must be positive, got 0"):
        t.update(np.array([car(), zero]))
    nan = car()
    nan[5] = float("nan")
    with pytest.raises(ValueError, match=r"boxes row 0: z must be finite"):
        t.update(np.array([nan]))
    assert t.frame_count == 0, "a refused frame changes nothing"


@pytest.mark.parametrize("bad", [np.ones((1, 7), dtype=bool), np.ones((1, 7), dtype=complex), [["a"] * 7]])
def test_boolean_complex_and_object_arrays_are_refused(bad):
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    with pytest.raises(ValueError, match="boxes must"):
        t.update(bad)
    with pytest.raises(ValueError, match="scores must hold real numbers"):
        t.update(np.array([car()]), scores=np.array([True]))
    with pytest.raises(ValueError, match="must hold real numbers"):
        mot3d.iou3d(np.ones(7, dtype=bool), np.array(car()))
    with pytest.raises(ValueError, match="must hold real numbers"):
        mot3d.linear_assignment(np.eye(2, dtype=complex))
    assert len(t.update(np.array([car()], dtype=np.int64))) == 1, "integer arrays are real numbers"


def test_noise_fields_must_be_numbers_and_config_shows_them():
    with pytest.raises(ValueError, match=r'noise\["process_variance"\] must be a number, got str'):
        mot3d.Tracker(preset="kitti-2020", category="Car", noise={"process_variance": "big"})
    with pytest.raises(ValueError, match="must be a number, got bool"):
        mot3d.Tracker(preset="kitti-2020", category="Car", noise={"process_variance": True})
    t = mot3d.Tracker(preset="kitti-2020", category="Car", noise={"measurement_variance": 0.5})
    assert t.config["noise"]["measurement_variance"] == 0.5
    assert set(t.config["noise"]) == {"initial_variance", "initial_velocity_variance", "process_variance",
                                      "process_velocity_variance", "measurement_variance"}


def test_first_id_is_range_checked_and_ids_never_overflow():
    for bad in (0, -1, 2**63 - 1, 2**63, 2**70):
        with pytest.raises(ValueError, match="first_id must be in 1.."):
            mot3d.Tracker(preset="kitti-2020", category="Car", first_id=bad)
    t = mot3d.Tracker(preset="kitti-2020", category="Car", first_id=2**63 - 2)
    assert t.update(np.array([car()])).ids.tolist() == [2**63 - 2]
    with pytest.raises(OverflowError, match="track IDs exhausted"):
        t.update(np.array([car(), car(30.0, 40.0)]))


def test_track_sequences_arguments_and_summary(data_dir, cli, tmp_path):
    dets = data_dir / "kitti/detection/pointrcnn_Car_val"
    s = mot3d.track_sequences(dets, tmp_path / "py", classes="Car", threads=2)
    assert s["classes"] == "Car" and s["preset"] == "kitti-2020" and s["threads"] == 2
    assert s["total_seconds"] >= s["tracking_seconds"] > 0
    subprocess.run([cli, "track", str(dets), "--classes", "Car", "--out", str(tmp_path / "cli"), "-q", "--json",
                    str(tmp_path / "cli.json")], check=True)
    from_cli = json.loads((tmp_path / "cli.json").read_text())
    assert set(from_cli) <= set(s), "the Python summary has every field of mot3d track --json"
    for key in ("sequences", "frames", "tracks", "preset", "classes"):
        assert s[key] == from_cli[key], key
    with pytest.raises(ValueError, match="given twice"):
        mot3d.track_sequences(dets, tmp_path / "x", classes=["Car", "Car"])
    with pytest.raises(ValueError, match="not both"):
        mot3d.track_sequences(dets, tmp_path / "x", preset="kitti-2020", config=tmp_path / "c.yaml")
    with pytest.raises(mot3d.ParseError, match="is a folder, not a file"):
        mot3d.track_sequences(dets, tmp_path / "x", config=tmp_path)
    with pytest.raises(mot3d.ParseError, match="given twice"):
        mot3d.track_sequences([dets, dets], tmp_path / "x")


def test_evaluate_takes_a_class_string_and_refuses_repeats(data_dir, tmp_path):
    gt, seqmap = data_dir / "kitti/label_02", data_dir / "kitti/seqmap_val.txt"
    ref = data_dir / "reference/ab3dmot_2020_car_val"
    one = mot3d.evaluate(gt, ref, seqmap=seqmap, classes="car")
    assert list(one["classes"]) == ["car"]
    assert one["summary"]["classes"] == ["car"]
    with pytest.raises(ValueError, match="given twice"):
        mot3d.evaluate(gt, ref, seqmap=seqmap, classes="car,Car")
    for bad in (0.0, -1.0, float("nan"), 1.5):
        with pytest.raises(ValueError, match="threshold"):
            mot3d.evaluate(gt, ref, seqmap=seqmap, classes="car", threshold=bad)
    with pytest.raises(ValueError, match="does not support --compat"):
        mot3d.evaluate(gt, ref, seqmap=seqmap, classes="car", protocol="nuscenes", compat="ab3dmot-2020")
    with pytest.raises(mot3d.ParseError, match="no results file for any"):
        mot3d.evaluate(gt, tmp_path, seqmap=seqmap, classes="car")


def test_review3_edge_cases_are_refused(tmp_path):
    """The third review's Python cases (issue 25, item 21): each is refused with a clear message instead of
    being taken as something else."""
    with pytest.raises(ValueError, match='no category "NoSuchClass"'):
        mot3d.Tracker(category="NoSuchClass")
    assert mot3d.Tracker(category="Car").config == mot3d.Tracker().config  # kitti-2020's Car: the defaults
    with pytest.raises(TypeError, match="min_hits must be an int, got bool"):
        mot3d.Tracker(min_hits=True)
    with pytest.raises(TypeError, match="max_age must be an int"):
        mot3d.Tracker(max_age=2.5)
    with pytest.raises(TypeError, match="threshold must be a number, got bool"):
        mot3d.Tracker(threshold=True)
    t = mot3d.Tracker()
    boxes = np.array([car()])
    with pytest.raises(TypeError, match="timestamp must be a number, got bool"):
        t.update(boxes, timestamp=True)
    m = np.eye(4)
    m[3, 0] = 0.5
    with pytest.raises(ValueError, match="last row must be 0 0 0 1"):
        t.update(boxes, ego_motion=m)
    t.update(boxes, ego_motion=np.eye(4))  # a rigid 4x4 is fine
    with pytest.raises(TypeError, match="never initialised"):
        mot3d.Tracker.__new__(mot3d.Tracker).update(boxes)
    with pytest.raises(TypeError, match="threads must be an int, got float"):
        mot3d.track_sequences(str(tmp_path), str(tmp_path / "out"), threads=1.9)
    with pytest.raises(ValueError, match="frame_period must be in"):
        mot3d.Tracker(frame_period=1e-320)
