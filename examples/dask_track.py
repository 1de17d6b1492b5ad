#!/usr/bin/env python3
"""Track many sequences on a dask.distributed cluster and merge the results.

Each sequence is tracked by a worker (the GIL is released inside mot3d, so a worker thread uses a core);
the client renumbers the track IDs as if all sequences had run one after another in sorted order, so the
merged output equals a single-process `mot3d track` run byte for byte.

    python3 examples/dask_track.py DETS_DIR [DETS_DIR ...] --out OUT [--scheduler tcp://host:8786]
                                   [--workers 2] [--preset kitti-2020] [--classes Car,Pedestrian]

Without --scheduler a LocalCluster with --workers processes is started on this machine.
"""

from __future__ import annotations

import argparse
import os
import pathlib
import tempfile

import mot3d


def sequences_of(dets_dirs):
    names = set()
    for d in dets_dirs:
        names.update(p.stem for p in pathlib.Path(d).glob("*.txt"))
    return sorted(names)


def track_one(name, dets_dirs, preset, classes):
    """Tracks one sequence; returns (name, result text, IDs it used)."""
    with tempfile.TemporaryDirectory() as tmp:
        seqmap = pathlib.Path(tmp) / "seqmap.txt"
        seqmap.write_text(f"{name} empty 000000 001000000\n")  # every frame mot3d reads (0..999,999)
        summary = mot3d.track_sequences(dets_dirs, pathlib.Path(tmp) / "out", preset=preset, classes=classes,
                                        seqmap=seqmap)
        text = (pathlib.Path(tmp) / "out" / "data" / f"{name}.txt").read_text()
    return name, text, summary["per_sequence"][0]["ids_used"]


def renumber(text, offset):
    lines = []
    for line in text.splitlines(keepends=True):
        frame, tid, rest = line.split(" ", 2)
        lines.append(f"{frame} {int(tid) + offset} {rest}")
    return "".join(lines)


def track_on_cluster(client, dets_dirs, out_dir, preset="kitti-2020", classes=None):
    """Submits one task per sequence, gathers them, writes out_dir/data/<seq>.txt. Returns the names."""
    dets_dirs = [os.fspath(d) for d in dets_dirs]
    names = sequences_of(dets_dirs)
    futures = [client.submit(track_one, n, dets_dirs, preset, classes, pure=False) for n in names]
    results = sorted(client.gather(futures))
    data = pathlib.Path(out_dir) / "data"
    data.mkdir(parents=True, exist_ok=True)
    offset = 0
    for name, text, used in results:
        tmp = data / f".{name}.txt.tmp"
        tmp.write_text(renumber(text, offset))
        tmp.replace(data / f"{name}.txt")  # complete files only
        offset += used
    return names


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dets", nargs="+", help="folders of AB3DMOT detection files")
    ap.add_argument("--out", required=True)
    ap.add_argument("--scheduler", help="address of a running dask scheduler (default: a LocalCluster)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--preset", default="kitti-2020")
    ap.add_argument("--classes", help="comma-separated classes (default: all of the preset)")
    args = ap.parse_args(argv)
    from dask.distributed import Client, LocalCluster

    classes = args.classes.split(",") if args.classes else None
    if args.scheduler:
        client = Client(args.scheduler)
        cluster = None
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    try:
        names = track_on_cluster(client, args.dets, args.out, args.preset, classes)
        print(f"dask_track: {len(names)} sequences on {len(client.scheduler_info()['workers'])} workers -> {args.out}")
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


if __name__ == "__main__":
    main()
