#!/usr/bin/env python3
"""Per-frame cost of mot3d.Tracker.update from Python on KITTI val Car (PointRCNN, 21 sequences).

    PYTHONPATH=build/python python3 bench/python_bench.py [--repeat 5] [--data ../shared/data]

Frames are split into numpy arrays first; only the update calls are timed (best of --repeat runs). The
binding's own cost a call is measured on empty frames (an empty (0, 7) array and scores): what is left of an
update when the C++ tracker has nothing to do.
"""

import argparse
import os
import pathlib
import time

import numpy as np

import mot3d


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", default=os.environ.get("MOT3D_DATA", pathlib.Path(__file__).resolve().parents[2] / "shared/data"))
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    folder = pathlib.Path(args.data) / "kitti/detection/pointrcnn_Car_val"
    sequences = []
    for f in sorted(folder.glob("*.txt")):
        d = np.loadtxt(f, delimiter=",", ndmin=2)
        frames = []
        for frame in range(int(d[:, 0].min()), int(d[:, 0].max()) + 1):
            sel = d[d[:, 0] == frame]
            frames.append((np.ascontiguousarray(sel[:, 7:14]), np.ascontiguousarray(sel[:, 6])))
        sequences.append(frames)
    n_frames = sum(len(s) for s in sequences)
    best = float("inf")
    for _ in range(args.repeat):
        start = time.perf_counter()
        for frames in sequences:
            t = mot3d.Tracker(preset="kitti-2020", category="Car")
            for boxes, scores in frames:
                t.update(boxes, scores=scores)
        best = min(best, time.perf_counter() - start)
    print(f"python_bench: {n_frames} frames in {best:.4f} s: {n_frames / best:,.0f} frames/s "
          f"({best / n_frames * 1e6:.1f} us per update, best of {args.repeat})")
    empty, no_scores, calls = np.zeros((0, 7)), np.zeros(0), 100_000
    t = mot3d.Tracker(preset="kitti-2020", category="Car")
    overhead = float("inf")
    for _ in range(args.repeat):
        start = time.perf_counter()
        for _ in range(calls):
            t.update(empty, scores=no_scores)
        overhead = min(overhead, time.perf_counter() - start)
    print(f"python_bench: an empty frame's update (the binding's cost a call) {overhead / calls * 1e6:.2f} us")


if __name__ == "__main__":
    main()
