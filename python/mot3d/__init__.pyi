"""Type stubs of mot3d (C++ core in mot3d._mot3d)."""

import os
from typing import Any, Dict, Iterable, List, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

PathLike = Union[str, os.PathLike[str]]
ArrayLike = npt.ArrayLike

__version__: str

class ParseError(ValueError):
    """Bad input in a file; ``file``, ``line`` and ``column`` locate it (0 when unknown)."""

    file: str
    line: int
    column: int
    reason: str

class TrackResult:
    """The tracks reported in one frame (M rows)."""

    @property
    def ids(self) -> npt.NDArray[np.int64]: ...
    @property
    def boxes(self) -> npt.NDArray[np.float64]: ...
    @property
    def scores(self) -> npt.NDArray[np.float64]: ...
    @property
    def info(self) -> Optional[npt.NDArray[np.float64]]: ...
    def __len__(self) -> int: ...

class Tracker:
    """AB3DMOT's online 3D multi-object tracker for one object class."""

    def __init__(
        self,
        preset: Optional[str] = None,
        category: Optional[str] = None,
        *,
        metric: Optional[str] = None,
        threshold: Optional[float] = None,
        algorithm: Optional[str] = None,
        min_hits: Optional[int] = None,
        max_age: Optional[int] = None,
        orientation_correction: Optional[bool] = None,
        angular_velocity: Optional[bool] = None,
        noise: Optional[Dict[str, float]] = None,
        first_id: int = 1,
        **fields: Union[bool, int, float, str],
    ) -> None: ...
    def update(
        self,
        boxes: ArrayLike,
        scores: Optional[ArrayLike] = None,
        info: Optional[ArrayLike] = None,
        box_order: str = "hwlxyzr",
        *,
        velocities: Optional[ArrayLike] = None,
        timestamp: Optional[float] = None,
        ego_motion: Optional[ArrayLike] = None,
    ) -> TrackResult: ...
    def reset(self) -> None: ...
    @property
    def tracks(self) -> List[Dict[str, Any]]: ...
    @property
    def frame_count(self) -> int: ...
    @property
    def next_id(self) -> int: ...
    @property
    def config(self) -> Dict[str, Any]: ...

def iou3d(a: ArrayLike, b: ArrayLike, box_order: str = "hwlxyzr") -> float: ...
def giou3d(a: ArrayLike, b: ArrayLike, box_order: str = "hwlxyzr") -> float: ...
def iou3d_matrix(A: ArrayLike, B: ArrayLike, box_order: str = "hwlxyzr") -> npt.NDArray[np.float64]: ...
def giou3d_matrix(A: ArrayLike, B: ArrayLike, box_order: str = "hwlxyzr") -> npt.NDArray[np.float64]: ...
def iou_bev_matrix(A: ArrayLike, B: ArrayLike, box_order: str = "hwlxyzr") -> npt.NDArray[np.float64]: ...
def giou_bev_matrix(A: ArrayLike, B: ArrayLike, box_order: str = "hwlxyzr") -> npt.NDArray[np.float64]: ...
def linear_assignment(
    cost: ArrayLike, maximize: bool = False
) -> Tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]: ...
def presets() -> Dict[str, Dict[str, Dict[str, Any]]]: ...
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
) -> Dict[str, Any]: ...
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
) -> Dict[str, Any]: ...

def track_nuscenes(
    dataroot: PathLike,
    detections: PathLike,
    out: PathLike,
    version: str = ...,
    split: str = ...,
    preset: Optional[str] = ...,
    classes: Optional[Union[str, Iterable[str]]] = ...,
    threads: int = ...,
    config: Optional[PathLike] = ...,
) -> dict: ...
def evaluate_nuscenes(
    dataroot: PathLike,
    results: PathLike,
    version: str = ...,
    split: str = ...,
    compat: Optional[str] = ...,
    out: Optional[PathLike] = ...,
    threads: int = ...,
) -> dict: ...

def read_waymo_objects(path: PathLike) -> Dict[str, Any]: ...
def write_waymo_objects(
    path: PathLike,
    context_name: Sequence[str],
    timestamp_micros: Any,
    boxes: Any,
    type: Any,
    id: Sequence[str],
    score: Any = ...,
    overlap_with_nlz: Any = ...,
    tracking_difficulty: Any = ...,
    detection_difficulty: Any = ...,
    num_lidar_points: Any = ...,
) -> None: ...
def convert_waymo(
    tfrecords: Union[PathLike, Sequence[PathLike]], out: PathLike, poses: Optional[PathLike] = ...
) -> dict: ...
def evaluate_waymo(
    gt: PathLike,
    results: PathLike,
    compat: Optional[str] = ...,
    json: Optional[PathLike] = ...,
    threads: int = ...,
) -> dict: ...
def track_waymo(
    detections: PathLike,
    out: PathLike,
    poses: Optional[PathLike] = ...,
    preset: Optional[str] = ...,
    classes: Optional[Union[str, Iterable[str]]] = ...,
    threads: int = ...,
    config: Optional[PathLike] = ...,
) -> dict: ...
