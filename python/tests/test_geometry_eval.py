"""Geometry helpers, assignment, batch tracking and evaluation from Python."""

import itertools
import json
import subprocess

import numpy as np
import pytest

import mot3d

BOX = np.array([1.5, 1.8, 4.0, 0.0, 1.6, 10.0, 0.0])  # h, w, l, x, y, z, rot_y


def test_iou_of_a_box_with_itself_and_a_quarter_turn():
    assert mot3d.iou3d(BOX, BOX) == 1.0
    turned = BOX.copy()
    turned[6] = np.pi / 2
    # 4 x 1.8 crossing 4 x 1.8 at right angles: I = 1.8^2, U = 2 * 7.2 - 3.24.
    assert mot3d.iou3d(BOX, turned) == pytest.approx(3.24 / (14.4 - 3.24))
    assert mot3d.giou3d(BOX, BOX) == 1.0


def test_matrices_agree_with_the_scalar_functions():
    rng = np.random.default_rng(0)
    a = np.tile(BOX, (5, 1)) + rng.normal(0, 0.5, (5, 7)) * [0, 0, 0, 1, 0.1, 1, 1]
    b = np.tile(BOX, (4, 1)) + rng.normal(0, 0.5, (4, 7)) * [0, 0, 0, 1, 0.1, 1, 1]
    m = mot3d.iou3d_matrix(a, b)
    g = mot3d.giou3d_matrix(a.astype(np.float32), b)
    assert m.shape == (5, 4)
    for i, j in itertools.product(range(5), range(4)):
        assert m[i, j] == pytest.approx(mot3d.iou3d(a[i], b[j]))
        assert g[i, j] == pytest.approx(mot3d.giou3d(a[i], b[j]), abs=1e-6)
    with pytest.raises(ValueError, match=r"A must have shape \(N, 7\), got \(5,\)"):
        mot3d.iou3d_matrix(np.zeros(5), b)


def test_linear_assignment_matches_brute_force():
    rng = np.random.default_rng(1)
    for rows, cols in [(3, 3), (2, 5), (5, 2), (4, 4)]:
        c = rng.random((rows, cols))
        r, k = mot3d.linear_assignment(c)
        best = min(
            sum(c[i, p[i]] for i in range(rows)) if rows <= cols else sum(c[p[j], j] for j in range(cols))
            for p in itertools.permutations(range(max(rows, cols)), min(rows, cols))
        )
        assert c[r, k].sum() == pytest.approx(best)
        assert len(r) == min(rows, cols) and list(r) == sorted(r)
    r, k = mot3d.linear_assignment(np.array([[4, 1, 3], [2, 0, 5], [3, 2, 2]]))
    assert list(k) == [1, 0, 2]
    r, k = mot3d.linear_assignment(np.array([[0.9, 0.8], [0.8, 0.1]]), maximize=True)
    assert list(k) == [1, 0]


def test_parse_error_carries_file_and_line(tmp_path):
    d = tmp_path / "dets"
    d.mkdir()
    (d / "0000.txt").write_text("0,2,1,1,2,2,0.9,1.5,1.8,4,0,1.6,10,0,0\n0,2,1,1,2,2,0.9,1.5,1.8\n")
    with pytest.raises(mot3d.ParseError) as e:
        mot3d.track_sequences(d, tmp_path / "out")
    assert isinstance(e.value, ValueError)
    assert e.value.line == 2
    assert e.value.file.endswith("0000.txt")
    assert "expected 15 fields, got 9" in str(e.value)


def test_track_and_evaluate_give_the_cli_figures(data_dir, cli, tmp_path):
    dets = [data_dir / f"kitti/detection/pointrcnn_{c}_val" for c in ("Car", "Pedestrian", "Cyclist")]
    summary = mot3d.track_sequences(dets, tmp_path / "py", preset="kitti-2020", threads=2)
    assert summary["sequences"] == 21 and summary["frames"] == 8008
    subprocess.run([cli, "track", *map(str, dets), "--out", str(tmp_path / "cli"), "-q"], check=True)
    for f in sorted((tmp_path / "cli/data").iterdir()):
        assert (tmp_path / "py/data" / f.name).read_text() == f.read_text()
    seqmap = data_dir / "kitti/seqmap_val.txt"
    got = mot3d.evaluate(data_dir / "kitti/label_02", tmp_path / "py", seqmap=seqmap, compat="ab3dmot-2020")
    subprocess.run([cli, "eval", "--gt", str(data_dir / "kitti/label_02"), "--results", str(tmp_path / "cli"),
                    "--seqmap", str(seqmap), "--compat", "ab3dmot-2020", "--json", str(tmp_path / "e.json")],
                   check=True, stdout=subprocess.DEVNULL)
    assert got == json.loads((tmp_path / "e.json").read_text())
    assert round(got["classes"]["car"]["sAMOTA"] * 100, 2) == 93.28
    assert got["classes"]["car"]["FN"] == 788


def test_nuscenes_protocol_equals_the_cli(data_dir, cli, tmp_path):
    seqmap = data_dir / "kitti/seqmap_val.txt"
    ref = data_dir / "reference/ab3dmot_2020_car_val"
    got = mot3d.evaluate(data_dir / "kitti/label_02", ref, seqmap=seqmap, classes=["car"], protocol="nuscenes")
    subprocess.run([cli, "eval", "--gt", str(data_dir / "kitti/label_02"), "--results", str(ref), "--seqmap",
                    str(seqmap), "--classes", "car", "--protocol", "nuscenes", "--json", str(tmp_path / "n.json")],
                   check=True, stdout=subprocess.DEVNULL)
    assert got == json.loads((tmp_path / "n.json").read_text())
    assert 0 < got["classes"]["car"]["AMOTA"] <= 1
    with pytest.raises(ValueError, match="protocol must be"):
        mot3d.evaluate(data_dir / "kitti/label_02", ref, seqmap=seqmap, protocol="mot17")
