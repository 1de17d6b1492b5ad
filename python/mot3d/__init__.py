"""mot3d: real-time 3D multi-object tracking (AB3DMOT) and 3D MOT evaluation.

The C++ library behind the ``mot3d`` command-line tool, from Python:

>>> import numpy as np, mot3d
>>> t = mot3d.Tracker(preset="kitti-2020", category="Car")
>>> r = t.update(np.array([[1.5, 1.6, 3.9, 2.0, 1.6, 20.0, 0.1]]))   # h, w, l, x, y, z, rot_y
>>> r.ids
array([1])

Boxes are in the KITTI rectified camera frame (x right, y down, z forward), (x, y, z) the bottom centre.
"""

from __future__ import annotations

import json as _json
import operator as _operator
import os as _os
from typing import Iterable, Optional, Sequence, Union

from ._mot3d import (  # noqa: F401  (re-exported)
    ParseError,
    Tracker,
    TrackResult,
    giou3d,
    giou3d_matrix,
    giou_bev_matrix,
    iou3d,
    iou3d_matrix,
    iou_bev_matrix,
    linear_assignment,
    presets,
)
from . import _mot3d

__all__ = [
    "ParseError",
    "Tracker",
    "TrackResult",
    "evaluate",
    "evaluate_nuscenes",
    "evaluate_waymo",
    "giou3d",
    "giou3d_matrix",
    "giou_bev_matrix",
    "iou3d",
    "iou3d_matrix",
    "iou_bev_matrix",
    "linear_assignment",
    "presets",
    "convert_waymo",
    "read_waymo_objects",
    "track_nuscenes",
    "track_sequences",
    "track_waymo",
    "write_waymo_objects",
]

__version__ = "0.1.0"

PathLike = Union[str, "_os.PathLike[str]"]


def track_sequences(
    dets_dir: Union[PathLike, Sequence[PathLike]],
    out_dir: PathLike,
    preset: Optional[str] = None,
    classes: Optional[Union[str, Iterable[str]]] = None,
    threads: int = 1,
    seqmap: Optional[PathLike] = None,
    config: Optional[PathLike] = None,
    poses: Optional[PathLike] = None,
    oxts: Optional[PathLike] = None,
    calib: Optional[PathLike] = None,
    compat: Optional[str] = None,
) -> dict:
    """Tracks folders of AB3DMOT detection files, as ``mot3d track`` does.

    preset (default "kitti-2020") or config (a YAML file), not both. classes: names, a list or one
    comma-separated string, each at most once (default: every class of the preset). Writes
    ``out_dir/data/<seq>.txt`` (KITTI tracking format) and returns the run's summary, the same fields as
    ``mot3d track --json`` (``sequences``, ``frames``, ``tracks``, ``tracking_seconds``, ``fps``,
    ``total_seconds``, ``preset``, ``classes``, ``threads``) and ``per_sequence`` (each sequence's ``name``,
    ``frames`` and ``ids_used``, the IDs it allocated: what a caller needs to renumber sequences tracked
    apart as if tracked in one run). Output is identical for any ``threads``. poses (a folder of pose
    files ``<seq>.txt``) or oxts with calib (folders of KITTI oxts and calibration files) give the ego's
    poses for ego-motion compensation, as ``--poses`` / ``--oxts --calib``. compat "ab3dmot-2022" is
    ``--compat ab3dmot-2022``: the AB3DMOT 2022 release's frame range, ID order and (with oxts) ego
    compensation. Raises ParseError (a ValueError) naming file and line for bad input, ValueError for bad
    arguments.
    """
    dirs = [dets_dir] if isinstance(dets_dir, (str, _os.PathLike)) else list(dets_dir)
    return _mot3d._track_sequences(
        [_os.fspath(d) for d in dirs],
        _os.fspath(out_dir),
        preset,
        None if config is None else _os.fspath(config),
        [] if classes is None else _names(classes, "classes"),
        _count(threads, "threads"),
        None if seqmap is None else _os.fspath(seqmap),
        None if poses is None else _os.fspath(poses),
        None if oxts is None else _os.fspath(oxts),
        None if calib is None else _os.fspath(calib),
        compat,
    )


def _count(value: object, what: str) -> int:
    """An int argument given as an int: not a bool, and not a float that int() would truncate."""
    if isinstance(value, bool) or not hasattr(type(value), "__index__"):
        raise TypeError(f"{what} must be an int, got {type(value).__name__}")
    return _operator.index(value)


def _names(value: Union[str, Iterable[str]], what: str) -> list:
    """A class list from a comma-separated string or an iterable of names."""
    if isinstance(value, str):
        return [v.strip() for v in value.split(",")]
    try:
        names = list(value)
    except TypeError:
        raise ValueError(f"{what} must be a string or a list of strings, got {type(value).__name__}") from None
    for n in names:
        if not isinstance(n, str):
            raise ValueError(f"{what} must hold strings, got {type(n).__name__}")
    return names


def evaluate(
    gt_dir: PathLike,
    results_dir: PathLike,
    seqmap: Optional[PathLike] = None,
    classes: Union[str, Iterable[str]] = ("car", "pedestrian", "cyclist"),
    mode: Optional[str] = None,
    threshold: Optional[float] = None,
    compat: Optional[str] = None,
    per_sequence: bool = False,
    protocol: str = "kitti",
) -> dict:
    """Evaluates KITTI tracking results, as ``mot3d eval`` does, and returns the same figures as its
    ``--json``: ``{"classes": {"car": {"sAMOTA": ..., "MOTA": ..., "curve": [...]}, ...}, "summary": ...}``.

    classes: names ("car", "pedestrian", "cyclist", "bicycle", "motorcycle", "bus", "trailer", "truck"),
    a list or one comma-separated string; each at most once. mode: "3d" (3D IoU, default threshold
    0.25), "2d" (image IoU, 0.5) or "dist" (BEV centre distance, 2 m). compat="ab3dmot-2020" reproduces
    AB3DMOT's arithmetic exactly, defects included. Every class also has HOTA, DetA, AssA, LocA, IDF1, ...
    (TrackEval's definitions); per_sequence=True adds "sequences". Undefined figures (no ground truth, no
    true positive) are None; "summary" averages the classes with ground truth, listed under
    "summary"["classes"]. protocol="nuscenes" returns nuScenes-style AMOTA / AMOTP instead (``threshold``
    is then the matching distance in metres, default 2; mode, compat and per_sequence are refused), as
    ``mot3d eval --protocol nuscenes --json``. Raises ValueError for bad options, ParseError for bad files.
    """
    text = _mot3d._evaluate_json(
        _os.fspath(gt_dir),
        _os.fspath(results_dir),
        None if seqmap is None else _os.fspath(seqmap),
        _names(classes, "classes"),
        mode,
        None if threshold is None else float(threshold),
        compat,
        bool(per_sequence),
        protocol,
    )
    return _json.loads(text)


def track_nuscenes(
    dataroot: PathLike,
    detections: PathLike,
    out: PathLike,
    version: str = "v1.0-trainval",
    split: str = "val",
    preset: Optional[str] = None,
    classes: Optional[Union[str, Iterable[str]]] = None,
    threads: int = 1,
    config: Optional[PathLike] = None,
) -> dict:
    """Tracks a nuScenes detection submission over a split, as ``mot3d track --format nuscenes`` does.

    dataroot holds ``version/*.json``; detections is a submission (``results_nusc.json``) covering the split
    exactly. Writes the tracking submission to ``out`` and returns the run's summary (the fields of
    ``mot3d track --json``). preset defaults to "nuscenes-2022". Raises ParseError for bad input.
    """
    return _mot3d._track_nuscenes(
        _os.fspath(dataroot),
        _os.fspath(detections),
        _os.fspath(out),
        str(version),
        str(split),
        preset,
        None if config is None else _os.fspath(config),
        [] if classes is None else _names(classes, "classes"),
        _count(threads, "threads"),
    )


def evaluate_nuscenes(
    dataroot: PathLike,
    results: PathLike,
    version: str = "v1.0-trainval",
    split: str = "val",
    compat: Optional[str] = None,
    out: Optional[PathLike] = None,
    threads: int = 1,
) -> dict:
    """Evaluates a nuScenes tracking submission as the official devkit does, as
    ``mot3d eval --format nuscenes`` does, and returns its ``metrics_summary.json`` as a dict
    (``amota``, ``amotp``, ..., ``label_metrics`` per class; undefined figures are NaN, as the devkit
    writes them). compat="nuscenes-devkit" keeps the devkit's gap interpolation defect (issue #1141).
    ``hota_idf1`` adds HOTA, DetA, AssA, LocA, IDF1, IDR and IDP per class (TrackEval's definitions with
    the similarity 1 - d / 2 m), which the devkit does not give. With out, writes
    ``out/metrics_summary.json``, ``out/metrics_details.json`` and ``out/metrics_hota_idf1.json``.
    threads (>= 1): the submission read beside the tables, classes evaluated side by side; the figures
    do not depend on it.
    """
    summary, extra = _mot3d._evaluate_nuscenes(
        _os.fspath(dataroot),
        _os.fspath(results),
        str(version),
        str(split),
        compat,
        None if out is None else _os.fspath(out),
        int(threads),
    )
    result = _json.loads(summary)
    result["hota_idf1"] = _json.loads(extra)
    return result


def read_waymo_objects(path: PathLike) -> dict:
    """Reads a Waymo Open Dataset ``Objects`` file (ground truth or predictions, as the official metrics
    read them) into columns: ``boxes`` (N, 7) float64 ``center_x, center_y, center_z, length, width,
    height, heading`` in each frame's vehicle frame, ``timestamp_micros`` int64, ``type`` int32
    (Label.Type: 1 vehicle, 2 pedestrian, 3 sign, 4 cyclist), ``score`` float32 (1.0 when unset),
    ``overlap_with_nlz`` bool, ``tracking_difficulty``, ``detection_difficulty`` and ``num_lidar_points``
    int32, and ``context_name`` and ``id`` lists of str. Raises ParseError for a file that is not one or a
    box that is not a box (non-finite, non-positive size, unknown type)."""
    return _mot3d._read_waymo_objects(_os.fspath(path))


def write_waymo_objects(
    path: PathLike,
    context_name: Sequence[str],
    timestamp_micros,
    boxes,
    type,
    id: Sequence[str],
    score=None,
    overlap_with_nlz=None,
    tracking_difficulty=None,
    detection_difficulty=None,
    num_lidar_points=None,
) -> None:
    """Writes boxes as a Waymo ``Objects`` file (atomically), the columns of read_waymo_objects, so that
    ``write_waymo_objects(out, **read_waymo_objects(f))`` copies a file. score defaults to 1.0,
    overlap_with_nlz to False, tracking_difficulty, detection_difficulty and num_lidar_points to 0
    (unset)."""
    import numpy as _np

    n = len(context_name)
    _mot3d._write_waymo_objects(
        _os.fspath(path),
        list(context_name),
        timestamp_micros,
        boxes,
        type,
        list(id),
        _np.ones(n) if score is None else score,
        _np.zeros(n) if overlap_with_nlz is None else _np.asarray(overlap_with_nlz, dtype=bool).astype(float),
        _np.zeros(n) if tracking_difficulty is None else tracking_difficulty,
        _np.zeros(n) if detection_difficulty is None else detection_difficulty,
        _np.zeros(n) if num_lidar_points is None else num_lidar_points,
    )


def evaluate_waymo(
    gt: PathLike,
    results: PathLike,
    compat: Optional[str] = None,
    json: Optional[PathLike] = None,
    threads: int = 1,
) -> dict:
    """Scores Waymo tracking results (an ``Objects`` file with track IDs) against the ground truth as the
    dataset's official tool does, as ``mot3d eval --format waymo`` does. Returns the ``--json`` document:
    ``breakdowns`` (the official 32 lines: name, type, range, level, mota, motp, miss, mismatch, fp,
    score_cutoff and the counts there), ``hota_idf1`` (HOTA, DetA, AssA, LocA, IDF1, IDR, IDP per type) and
    ``printout`` (the official tool's stdout, byte for byte). compat="waymo" scores contexts the ground
    truth lacks as false positives instead of refusing them. With json, also writes the document there."""
    if compat not in (None, "waymo"):
        raise ValueError(f"compat must be None or 'waymo', got {compat!r}")
    text, printout = _mot3d._evaluate_waymo(
        _os.fspath(gt), _os.fspath(results), compat == "waymo", None if json is None else _os.fspath(json),
        _count(threads, "threads"))
    result = _json.loads(text)
    result["printout"] = printout
    return result


def track_waymo(
    detections: PathLike,
    out: PathLike,
    poses: Optional[PathLike] = None,
    preset: Optional[str] = None,
    classes: Optional[Union[str, Iterable[str]]] = None,
    threads: int = 1,
    config: Optional[PathLike] = None,
) -> dict:
    """Tracks Waymo detections (an ``Objects`` file), as ``mot3d track --format waymo`` does: per context and
    type, following the ego with poses (a folder of ``<context>.txt``), and writes the tracks to ``out`` as
    an ``Objects`` file with track IDs. Returns the run's summary. preset defaults to "waymo"."""
    return _mot3d._track_waymo(
        _os.fspath(detections),
        _os.fspath(out),
        None if poses is None else _os.fspath(poses),
        preset,
        None if config is None else _os.fspath(config),
        [] if classes is None else _names(classes, "classes"),
        _count(threads, "threads"),
    )


def convert_waymo(
    tfrecords: Union[PathLike, Sequence[PathLike]], out: PathLike, poses: Optional[PathLike] = None
) -> dict:
    """``mot3d convert --format waymo``: the laser labels of Waymo segment files (TFRecords of Frame
    records, no TensorFlow) into the ground-truth ``Objects`` file ``out`` and, with poses, one pose file a
    context. Returns the counts (files, frames, contexts, boxes)."""
    files = [tfrecords] if isinstance(tfrecords, (str, _os.PathLike)) else list(tfrecords)
    return _mot3d._convert_waymo([_os.fspath(f) for f in files], _os.fspath(out),
                                 None if poses is None else _os.fspath(poses))
