#!/usr/bin/env python3
"""Track one KITTI sequence from Python and draw the tracks in bird's-eye view (matplotlib).

    python3 examples/track_kitti_bev.py [DETECTION_FILE] [--out tracks_bev.png]

DETECTION_FILE defaults to ../shared/data/kitti/detection/pointrcnn_Car_val/0001.txt (AB3DMOT format).
Run it cell by cell in a notebook if you like: every step is a plain top-level statement in main().
"""

from __future__ import annotations

import argparse
import os
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import mot3d  # noqa: E402

DEFAULT = pathlib.Path(os.environ.get("MOT3D_DATA", pathlib.Path(__file__).resolve().parents[2] / "shared/data"))


def bev_corners(box):
    """The 4 BEV corners (x, z) of an (h, w, l, x, y, z, rot_y) box: length along (cos, -sin) of rot_y."""
    h, w, l, x, y, z, ry = box
    c, s = np.cos(ry), np.sin(ry)
    u = np.array([c, -s]) * l / 2
    v = np.array([s, c]) * w / 2
    centre = np.array([x, z])
    return np.array([centre + u + v, centre - u + v, centre - u - v, centre + u - v, centre + u + v])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("detections", nargs="?", default=DEFAULT / "kitti/detection/pointrcnn_Car_val/0001.txt")
    ap.add_argument("--out", default="tracks_bev.png")
    args = ap.parse_args(argv)

    dets = np.loadtxt(args.detections, delimiter=",", ndmin=2)
    tracker = mot3d.Tracker(preset="kitti-2020", category="Car")
    paths = {}  # id -> list of (x, z)
    last_boxes = {}
    for frame in range(int(dets[:, 0].min()), int(dets[:, 0].max()) + 1):
        sel = dets[dets[:, 0] == frame]
        result = tracker.update(sel[:, 7:14], scores=sel[:, 6])
        for tid, box in zip(result.ids, result.boxes):
            paths.setdefault(int(tid), []).append((box[3], box[5]))
            last_boxes[int(tid)] = box

    fig, ax = plt.subplots(figsize=(8, 8))
    cmap = plt.get_cmap("tab20")
    for k, (tid, pts) in enumerate(sorted(paths.items())):
        pts = np.array(pts)
        color = cmap(k % 20)
        ax.plot(pts[:, 0], pts[:, 1], "-", color=color, linewidth=1.5)
        corners = bev_corners(last_boxes[tid])
        ax.plot(corners[:, 0], corners[:, 1], "-", color=color, linewidth=1)
        ax.text(pts[-1, 0], pts[-1, 1], str(tid), fontsize=7, color=color)
    ax.plot([0], [0], "k^", markersize=10)
    ax.set_xlabel("x (m, right)")
    ax.set_ylabel("z (m, forward)")
    ax.set_title(f"{len(paths)} tracks, {pathlib.Path(args.detections).name} (camera frame, bird's-eye view)")
    ax.set_aspect("equal")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.out, dpi=110)
    print(f"track_kitti_bev: {len(paths)} tracks -> {args.out}")


if __name__ == "__main__":
    main()
