"""The Python tracker: same tracks as the CLI, input handling, reuse, threads."""

import inspect
import os
import subprocess
import threading

import numpy as np
import pytest

import mot3d


def load_dets(path):
    d = np.loadtxt(path, delimiter=",", ndmin=2)
    return d


def run_python(dets, **tracker_args):
    """Tracks an AB3DMOT detection array frame by frame; returns KITTI result rows as tuples."""
    t = mot3d.Tracker(**tracker_args)
    rows = []
    first, last = int(dets[:, 0].min()), int(dets[:, 0].max())
    for frame in range(first, last + 1):
        sel = dets[dets[:, 0] == frame]
        info = np.concatenate([sel[:, 14:15], sel[:, 2:6]], axis=1)  # alpha, 2D box
        r = t.update(sel[:, 7:14], scores=sel[:, 6], info=info)
        for k in range(len(r)):
            rows.append((frame, int(r.ids[k]), *np.round(r.info[k], 6), *np.round(r.boxes[k], 6), round(r.scores[k], 6)))
    return rows


def read_results(path):
    rows = []
    for line in open(path):
        f = line.split()
        vals = [float(x) for x in f[5:]]
        rows.append((int(f[0]), int(f[1]), *vals[:5], *vals[5:12], vals[12]))
    return rows


def test_same_tracks_as_the_cli(data_dir, cli, tmp_path):
    seqmap = tmp_path / "seqmap.txt"
    seqmap.write_text("0001 empty 000000 000447\n")
    dets_dir = data_dir / "kitti/detection/pointrcnn_Car_val"
    subprocess.run([cli, "track", str(dets_dir), "--seqmap", str(seqmap), "--classes", "Car", "--out",
                    str(tmp_path / "out"), "-q"], check=True)
    expected = read_results(tmp_path / "out/data/0001.txt")
    got = run_python(load_dets(dets_dir / "0001.txt"), preset="kitti-2020", category="Car")
    assert len(got) == len(expected)
    for a, b in zip(got, expected):
        assert a[:2] == b[:2]
        np.testing.assert_allclose(a[2:], b[2:], atol=2e-6)


def test_boxes_in_both_orders_and_dtypes():
    hwl = np.array([[1.5, 1.6, 3.9, 2.0, 1.6, 20.0, 0.1], [1.4, 1.7, 4.2, -6.0, 1.7, 30.0, -1.2]])
    xyz = hwl[:, [3, 4, 5, 6, 2, 1, 0]]
    results = []
    for boxes, order in ((hwl, "hwlxyzr"), (hwl.astype(np.float32), "hwlxyzr"), (xyz, "xyzylwh")):
        t = mot3d.Tracker(preset="kitti-2020", category="Car")
        r = t.update(boxes, box_order=order)
        assert r.ids.dtype == np.int64 and r.ids.shape == (2,)
        assert r.boxes.shape == (2, 7) and r.boxes.dtype == np.float64
        back = r.boxes if order == "hwlxyzr" else r.boxes[:, [6, 5, 4, 0, 1, 2, 3]]
        results.append(back)
    np.testing.assert_allclose(results[0], hwl[::-1])  # newest first, as AB3DMOT reports
    np.testing.assert_allclose(results[1], hwl[::-1], rtol=1e-6)
    np.testing.assert_allclose(results[2], hwl[::-1])


def test_non_contiguous_input():
    wide = np.zeros((3, 14))
    wide[:, ::2] = [[1.5, 1.6, 3.9, 2.0, 1.6, 20.0, 0.1]] * 3
    wide[1, ::2][3] = 10.0
    wide[2, ::2][3] = -10.0
    boxes = wide[:, ::2]
    assert not boxes.flags["C_CONTIGUOUS"]
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    r = t.update(boxes)
    assert sorted(r.boxes[:, 3].tolist()) == [-10.0, 2.0, 10.0]


def test_empty_frames():
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    for empty in (np.zeros((0, 7)), np.array([]), []):
        r = t.update(empty)
        assert len(r) == 0 and r.boxes.shape == (0, 7)
    assert t.frame_count == 3


def test_bad_input_is_a_clear_value_error():
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    bad = np.array([[1.5, 1.6, 3.9, np.nan, 1.6, 20.0, 0.1]])
    with pytest.raises(ValueError, match="boxes row 0: x must be finite, got nan"):
        t.update(bad)
    with pytest.raises(ValueError, match=r"boxes must have shape \(N, 7\), got \(2, 6\)"):
        t.update(np.zeros((2, 6)))
    with pytest.raises(ValueError, match=r"scores must have shape \(1,\)"):
        t.update(np.ones((1, 7)), scores=np.ones(2))
    with pytest.raises(ValueError, match="h must be positive, got -1"):
        t.update(np.array([[-1.0, 1.6, 3.9, 0, 1.6, 20.0, 0.1]]))
    with pytest.raises(ValueError, match="unknown preset"):
        mot3d.Tracker(preset="kitti-1999", category="Car")
    with pytest.raises(ValueError, match="min_hits must be at least 1"):
        mot3d.Tracker(min_hits=0)
    assert t.frame_count == 0  # nothing was processed


def test_keyword_config_and_tracks_state():
    t = mot3d.Tracker(metric="dist_3d", threshold=2.0, algorithm="greedy", min_hits=1, max_age=3,
                      angular_velocity=True, noise={"measurement_variance": 0.5})
    assert t.config["metric"] == "dist_3d" and t.config["max_age"] == 3
    for f in range(5):
        t.update(np.array([[1.5, 1.6, 3.9, 0.0, 1.6, 10.0 + f, 0.0]]))
    (track,) = t.tracks
    assert track["state"].shape == (11,)
    assert track["covariance"].shape == (11, 11)
    np.testing.assert_allclose(track["covariance"], track["covariance"].T)
    assert track["velocity"][2] == pytest.approx(1.0, abs=0.1)
    assert track["status"] == "confirmed"


def test_reuse_after_reset(data_dir):
    dets = load_dets(data_dir / "kitti/detection/pointrcnn_Car_val/0006.txt")
    t = mot3d.Tracker(preset="kitti-2020", category="Car")

    def run():
        out = []
        for frame in range(int(dets[:, 0].max()) + 1):
            sel = dets[dets[:, 0] == frame]
            r = t.update(sel[:, 7:14], scores=sel[:, 6])
            out.append((r.ids.copy(), r.boxes.copy()))
        return out

    first = run()
    t.reset()
    second = run()
    assert len(first) == len(second)
    for (i1, b1), (i2, b2) in zip(first, second):
        np.testing.assert_array_equal(i1, i2)
        np.testing.assert_array_equal(b1, b2)


def test_two_trackers_in_two_threads(data_dir):
    dets = load_dets(data_dir / "kitti/detection/pointrcnn_Car_val/0019.txt")
    expected = run_python(dets, preset="kitti-2020", category="Car")
    results = [None, None]

    def work(k):
        results[k] = run_python(dets, preset="kitti-2020", category="Car")

    threads = [threading.Thread(target=work, args=(k,)) for k in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    assert results[0] == expected and results[1] == expected


def test_info_follows_coasting_tracks():
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    box = np.array([[1.5, 1.6, 3.9, 0.0, 1.6, 10.0, 0.0]])
    for f in range(4):
        r = t.update(box, info=np.array([[float(f), 7.0]]))
    r = t.update(np.zeros((0, 7)), info=np.zeros((0, 2)))
    assert len(r) == 1
    np.testing.assert_array_equal(r.info, [[3.0, 7.0]])  # the last matched detection's row


def test_every_argument_form_gives_the_same_tracks(data_dir):
    """update() reads float64 C-contiguous arrays itself and hands every other form (lists, float32,
    strided views, positional or keyword, the long box_order spellings) to the general path: same tracks."""
    dets = load_dets(data_dir / "kitti/detection/pointrcnn_Car_val/0001.txt")
    frames = []
    for frame in range(int(dets[:, 0].min()), int(dets[:, 0].max()) + 1):
        sel = dets[dets[:, 0] == frame]
        frames.append((np.ascontiguousarray(sel[:, 7:14]), np.ascontiguousarray(sel[:, 6])))
    forms = {
        "float64 keyword": lambda b, s: dict(boxes=b, scores=s),
        "float64 positional": lambda b, s: dict(args=(b, s)),
        "float64 all positional": lambda b, s: dict(args=(b, s, None, "hwlxyzr")),
        "float32": lambda b, s: dict(boxes=b.astype(np.float32).astype(np.float64), scores=s),
        "strided": lambda b, s: dict(boxes=np.repeat(b, 2, axis=1)[:, ::2], scores=s),
        "lists": lambda b, s: dict(boxes=b.tolist(), scores=s.tolist()),
        "long order name": lambda b, s: dict(boxes=b, scores=s, box_order="h,w,l,x,y,z,rot_y"),
    }
    results = {}
    for name, form in forms.items():
        t = mot3d.Tracker(preset="kitti-2020", category="Car")
        out = []
        for b, s in frames:
            kw = form(b, s)
            r = t.update(*kw.pop("args", ()), **kw)
            out.append((r.ids.tolist(), r.boxes.tobytes(), r.scores.tobytes(), r.info))
        results[name] = out
    want = results.pop("float64 keyword")
    assert len(want) == len(frames) and sum(len(ids) for ids, *_ in want) > 100
    for name, got in results.items():
        if name == "float32":  # its boxes differ by float32 rounding: only the float64 forms must agree bit for bit
            continue
        assert got == want, name


def test_update_argument_errors_are_python_type_errors():
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    b = np.array([[1.5, 1.6, 3.9, 0.0, 1.6, 10.0, 0.0]])
    with pytest.raises(TypeError):
        t.update(b, boxes=b)  # given twice
    with pytest.raises(TypeError):
        t.update(b, score=[1.0])  # no such parameter
    with pytest.raises(TypeError):
        t.update(b, None, None, "hwlxyzr", 5)  # too many
    with pytest.raises(TypeError):
        t.update()
    with pytest.raises(ValueError, match="box_order"):
        t.update(b, box_order="xyz")
    assert t.frame_count == 0
    sig = inspect.signature(mot3d.Tracker.update)
    assert list(sig.parameters) == ["self", "boxes", "scores", "info", "box_order", "velocities", "timestamp",
                                    "ego_motion"]
    assert "Processes one frame" in mot3d.Tracker.update.__doc__


def test_subclasses_update_only_once_built():
    class Mine(mot3d.Tracker):
        def __init__(self):
            super().__init__(preset="kitti-2020", category="Car")

    class Unbuilt(mot3d.Tracker):
        def __init__(self):
            pass

    b = np.array([[1.5, 1.6, 3.9, 0.0, 1.6, 10.0, 0.0]])
    assert Mine().update(b).ids.tolist() == [1]
    with pytest.raises(TypeError):
        Unbuilt().update(b)


def test_info_rows_stay_once_given_whatever_the_array_form():
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    b = np.array([[1.5, 1.6, 3.9, 0.0, 1.6, 10.0, 0.0]])
    assert t.update(b, info=np.array([[5.0, 6.0]])).info.tolist() == [[5.0, 6.0]]
    r = t.update(b, scores=np.array([0.9]))  # float64 arrays, no info: still an info column, NaN for this frame
    assert r.info.shape == (1, 2) and np.isnan(r.info).all()


def test_every_config_field_is_a_keyword_and_a_config_entry():
    t = mot3d.Tracker("kitti-mot3d", "Pedestrian", two_stage_score=0.5, time_aware=True, frame_period=0.05)
    c = t.config
    assert c["two_stage_score"] == 0.5 and c["time_aware"] is True and c["frame_period"] == 0.05
    assert c["score_decay"] == 2.0 and c["min_report_score"] == 0.0  # the preset's
    assert c["score_floor"] == float("-inf") and c["association"] == "sparse"
    with pytest.raises(TypeError, match="unknown keyword argument \"two_stage\""):
        mot3d.Tracker(two_stage=1.0)
    with pytest.raises(ValueError, match="nms_threshold must be in"):
        mot3d.Tracker(nms_threshold=0.0)
    with pytest.raises(ValueError, match="score_decay must be a number, got list"):
        mot3d.Tracker(score_decay=[1])


def test_two_stage_keeps_a_track_on_a_weak_detection():
    t = mot3d.Tracker(min_hits=1, two_stage_score=0.5)
    box = np.array([[1.5, 1.8, 4.0, 0.0, 1.6, 20.0, 0.0]])
    first = t.update(box, scores=np.array([0.9]))
    weak = t.update(box, scores=np.array([0.2]))
    assert list(weak.ids) == list(first.ids)


def test_frame_context_from_python():
    # A car standing 25 m ahead while the ego turns 20 degrees a frame: with ego_motion one track all along.
    yaw = np.deg2rad(20.0)
    rot = np.array([[np.cos(yaw), 0.0, np.sin(yaw)], [0.0, 1.0, 0.0], [-np.sin(yaw), 0.0, np.cos(yaw)]])
    current_from_previous = np.hstack([rot.T, np.zeros((3, 1))])
    p = np.array([0.0, 1.6, 25.0])
    with_motion, without = mot3d.Tracker(min_hits=1), mot3d.Tracker(min_hits=1)
    ids_with, ids_without = set(), set()
    for f in range(4):
        box = np.array([[1.5, 1.8, 4.0, p[0], p[1], p[2], 0.0]])
        ids_with |= set(with_motion.update(box, ego_motion=current_from_previous if f else None).ids)
        ids_without |= set(without.update(box).ids)
        p = current_from_previous[:, :3] @ p
    assert len(ids_with) == 1 and len(ids_without) > 1
    # Velocities and time steps reach the filter.
    t = mot3d.Tracker(min_hits=1, detection_velocity=True, time_aware=True, frame_period=0.5)
    t.update(np.array([[1.5, 1.8, 4.0, 0.0, 1.6, 20.0, 0.0]]), velocities=np.array([[2.0, 0.0]]), timestamp=1.0)
    assert t.update(np.zeros((0, 7)), timestamp=1.75).boxes[0, 3] == pytest.approx(1.5)
    with pytest.raises(ValueError, match="velocities must have shape"):
        t.update(np.zeros((1, 7)) + 1, velocities=np.zeros((1, 3)))
    with pytest.raises(ValueError, match="rigid"):
        t.update(np.zeros((0, 7)), ego_motion=np.eye(4) * 2)


def test_track_sequences_takes_poses(tmp_path):
    # The turning-ego scenario from `mot3d simulate`: its poses change the tracks; a missing folder is refused.
    cli = os.environ.get("MOT3D_CLI")
    if not cli:
        pytest.skip("MOT3D_CLI (the mot3d binary, set by ctest) is not given")
    subprocess.run([str(cli), "simulate", "--out", str(tmp_path), "--sequences", "1", "--frames", "60", "--cars",
                    "0", "--pedestrians", "0", "--cyclists", "0", "--crossing-pairs", "0", "--parked-cars", "12",
                    "--ego-speed", "8", "--ego-yaw-rate", "0.35", "--false-positives", "0"], check=True,
                   capture_output=True)
    plain = mot3d.track_sequences(tmp_path / "detection", tmp_path / "a", classes="Car")
    posed = mot3d.track_sequences(tmp_path / "detection", tmp_path / "b", classes="Car", poses=tmp_path / "poses")
    assert posed["tracks"] < plain["tracks"]
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="no pose file for sequence 0000"):
        mot3d.track_sequences(tmp_path / "detection", tmp_path / "c", classes="Car", poses=tmp_path / "empty")
    with pytest.raises(ValueError, match="expected 13 fields, got 17"):  # a label file is no pose file
        mot3d.track_sequences(tmp_path / "detection", tmp_path / "d", classes="Car", poses=tmp_path / "label_02")


def test_track_sequences_reproduces_the_2022_release_with_compat(data_dir, tmp_path):
    # compat="ab3dmot-2022" without ego motion: the AB3DMOT 2022 release's Car val tracks, file for file.
    kitti = data_dir / "kitti"
    mot3d.track_sequences(kitti / "detection/pointrcnn_Car_val", tmp_path, preset="kitti-2022",
                          seqmap=kitti / "seqmap_val.txt", compat="ab3dmot-2022")
    ref = data_dir / "reference/ab3dmot_2022_car_val_noego/data"
    names = sorted(p.name for p in ref.iterdir())
    assert names == sorted(p.name for p in (tmp_path / "data").iterdir())
    for name in names:
        assert (tmp_path / "data" / name).read_bytes() == (ref / name).read_bytes(), name
    with pytest.raises(ValueError, match="unknown compat mode"):
        mot3d.track_sequences(kitti / "detection/pointrcnn_Car_val", tmp_path / "b", compat="ab3dmot-2020")
    with pytest.raises(ValueError, match="not pose files"):
        mot3d.track_sequences(kitti / "detection/pointrcnn_Car_val", tmp_path / "c", compat="ab3dmot-2022",
                              poses=tmp_path)
