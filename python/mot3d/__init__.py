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
    "giou3d",
    "giou3d_matrix",
    "giou_bev_matrix",
    "iou3d",
    "iou3d_matrix",
    "iou_bev_matrix",
    "linear_assignment",
    "presets",
    "track_sequences",
]

__version__ = "0.1.0"

PathLike = Union[str, "_os.PathLike[str]"]


def track_sequences(
    dets_dir: Union[PathLike, Sequence[PathLike]],
    out_dir: PathLike,
    preset: str = "kitti-2020",
    classes: Optional[Iterable[str]] = None,
    threads: int = 1,
    seqmap: Optional[PathLike] = None,
    config: Optional[PathLike] = None,
) -> dict:
    """Tracks folders of AB3DMOT detection files, as ``mot3d track`` does.

    Writes ``out_dir/data/<seq>.txt`` (KITTI tracking format) and returns the run's summary:
    ``sequences``, ``frames``, ``tracks``, ``tracking_seconds``, ``fps`` and ``per_sequence`` (each
    sequence's ``name``, ``frames`` and ``ids_used``, the IDs it allocated: what a caller needs to renumber
    sequences tracked apart as if tracked in one run). Output is identical for any ``threads``. Raises ParseError (a ValueError) naming file and line for bad input.
    """
    dirs = [dets_dir] if isinstance(dets_dir, (str, _os.PathLike)) else list(dets_dir)
    return _mot3d._track_sequences(
        [_os.fspath(d) for d in dirs],
        _os.fspath(out_dir),
        preset,
        None if config is None else _os.fspath(config),
        [] if classes is None else list(classes),
        int(threads),
        None if seqmap is None else _os.fspath(seqmap),
    )


def evaluate(
    gt_dir: PathLike,
    results_dir: PathLike,
    seqmap: Optional[PathLike] = None,
    classes: Iterable[str] = ("car", "pedestrian", "cyclist"),
    mode: str = "3d",
    threshold: Optional[float] = None,
    compat: Optional[str] = None,
    per_sequence: bool = False,
    protocol: str = "kitti",
) -> dict:
    """Evaluates KITTI tracking results, as ``mot3d eval`` does, and returns the same figures as its
    ``--json``: ``{"classes": {"car": {"sAMOTA": ..., "MOTA": ..., "curve": [...]}, ...}, "summary": ...}``.

    mode: "3d" (3D IoU, default threshold 0.25), "2d" (image IoU, 0.5) or "dist" (BEV centre distance,
    2 m). compat="ab3dmot-2020" reproduces AB3DMOT's arithmetic exactly, defects included. Every class also
    has HOTA, DetA, AssA, LocA, IDF1, ... (TrackEval's definitions); per_sequence=True adds "sequences".
    protocol="nuscenes" returns nuScenes-style AMOTA / AMOTP instead (``threshold`` is then the matching
    distance in metres, default 2), as ``mot3d eval --protocol nuscenes --json``.
    """
    if protocol == "nuscenes":
        if compat is not None or per_sequence or mode != "3d":
            raise ValueError("protocol='nuscenes' takes no compat, per_sequence or mode")
        return _json.loads(
            _mot3d._evaluate_nuscenes_json(
                _os.fspath(gt_dir),
                _os.fspath(results_dir),
                None if seqmap is None else _os.fspath(seqmap),
                list(classes),
                threshold,
            )
        )
    if protocol != "kitti":
        raise ValueError(f"protocol must be 'kitti' or 'nuscenes', got {protocol!r}")
    text = _mot3d._evaluate_json(
        _os.fspath(gt_dir),
        _os.fspath(results_dir),
        None if seqmap is None else _os.fspath(seqmap),
        list(classes),
        mode,
        threshold,
        compat,
        bool(per_sequence),
    )
    return _json.loads(text)
