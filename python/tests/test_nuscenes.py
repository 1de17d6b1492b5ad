"""nuScenes from Python: the same run as `mot3d track --format nuscenes` then `mot3d eval --format nuscenes`,
and the devkit's reference figures in compat mode (../shared/data/reference/nuscenes_devkit_synth)."""

import json
import math
import subprocess

import pytest

import mot3d


def test_track_then_evaluate_the_synthetic_root_as_the_cli_does(data_dir, cli, tmp_path):
    root = data_dir / "reference/nuscenes_devkit_synth"
    summary = mot3d.track_nuscenes(root, root / "results_det.json", tmp_path / "py.json")
    assert summary["sequences"] == 8 and summary["frames"] == 312 and summary["preset"] == "nuscenes-2022"
    subprocess.run([cli, "track", "--format", "nuscenes", "--dataroot", str(root), str(root / "results_det.json"),
                    "--out", str(tmp_path / "cli.json"), "-q"], check=True)
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    got = mot3d.evaluate_nuscenes(root, tmp_path / "py.json", out=tmp_path / "metrics")
    assert 0.0 < got["amota"] <= 1.0
    assert set(got["label_metrics"]["amota"]) == {"bicycle", "bus", "car", "motorcycle", "pedestrian", "trailer",
                                                  "truck"}
    written = json.loads((tmp_path / "metrics/metrics_summary.json").read_text())
    assert written["amota"] == got["amota"]
    assert 0.0 < got["hota_idf1"]["car"]["HOTA"] <= 1.0 and 0.0 < got["hota_idf1"]["car"]["IDF1"] <= 1.0
    assert json.loads((tmp_path / "metrics/metrics_hota_idf1.json").read_text()) == got["hota_idf1"]


def test_threads_change_no_figure(data_dir):
    root = data_dir / "reference/nuscenes_devkit_synth"
    one = mot3d.evaluate_nuscenes(root, root / "results_trk.json", compat="nuscenes-devkit")
    two = mot3d.evaluate_nuscenes(root, root / "results_trk.json", compat="nuscenes-devkit", threads=2)
    for result in (one, two):
        result.pop("eval_time")
    assert json.dumps(one, sort_keys=True) == json.dumps(two, sort_keys=True)
    with pytest.raises(ValueError, match="threads must be at least 1"):
        mot3d.evaluate_nuscenes(root, root / "results_trk.json", threads=0)


def test_compat_mode_gives_the_devkits_figures(data_dir):
    root = data_dir / "reference/nuscenes_devkit_synth"
    ref = json.loads((root / "metrics_summary.json").read_text())
    got = mot3d.evaluate_nuscenes(root, root / "results_trk.json", compat="nuscenes-devkit")
    for metric in ("amota", "amotp", "mota", "motp", "recall", "faf", "tid", "lgd"):
        assert got[metric] == pytest.approx(ref[metric], abs=1e-9), metric
    for metric in ("ids", "frag", "tp", "fp", "fn", "mt", "ml"):
        assert got[metric] == ref[metric], metric
    for cls, value in ref["label_metrics"]["amota"].items():
        assert math.isnan(value) == math.isnan(got["label_metrics"]["amota"][cls])


def test_bad_input_raises_parse_error(data_dir, tmp_path):
    root = data_dir / "reference/nuscenes_devkit_synth"
    (tmp_path / "partial.json").write_text('{"meta": {}, "results": {}}')
    with pytest.raises(mot3d.ParseError, match="misses 312 of the split's 312 samples"):
        mot3d.evaluate_nuscenes(root, tmp_path / "partial.json")
    with pytest.raises(ValueError, match="compat"):
        mot3d.evaluate_nuscenes(root, root / "results_trk.json", compat="ab3dmot-2020")
    with pytest.raises(ValueError, match="not a split of"):
        mot3d.track_nuscenes(root, root / "results_det.json", tmp_path / "x.json", split="mini_val")
