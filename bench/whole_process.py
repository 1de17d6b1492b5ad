#!/usr/bin/python3
"""What a user's run costs: whole `mot3d` processes, cold, on files, beside the warm benchmarks.

    bench/whole_process.py [BUILD_DIR] [--runs N] [--quick] [--write]

Cases (each process run N times, default 11; medians):
  track-kitti   `mot3d track` KITTI val Car, kitti-2020, --threads 1: wall, user, system, peak memory
  dense-1000    `mot3d simulate --cars 1000 --tiles 10` (100 frames, 352 detections a frame), tracked with
                kitti-2020 and kitti-2022 through the CLI: its `tracking_seconds` as frames/s, beside
                BM_TrackerDenseScene on the same scenario (the benchmark keeps the simulator's full precision,
                the CLI reads the files' six decimals)
  dense-4000    the same at 4,000 cars over 40 roads (skipped with --quick)
  nuscenes      `mot3d eval --format nuscenes --compat nuscenes-devkit` on a 150-scene root with about the
                real dataset's annotation density (145k annotations, a 77 MB sample_annotation.json), on one
                thread and on two (skipped with --quick)

Needs a Release build with the benchmarks (scripts/build.sh), hyperfine (apt-get install -y hyperfine) and the
shared data (MOT3D_DATA, default ../shared/data). Prints a Markdown table with the date and the machine's
load; run it on a quiet machine, and compare figures within one run. With --write (a full run only) the table
also goes into README.md and docs/speed-and-scale.md, between their <!-- whole-process:begin --> and
<!-- whole-process:end --> markers.
"""

import argparse
import datetime
import json
import os
import re
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
parser = argparse.ArgumentParser(description="Whole mot3d processes beside the warm benchmarks.")
parser.add_argument("build", nargs="?", default=str(ROOT / "build"), help="build folder (default build/)")
parser.add_argument("--runs", type=int, default=11, help="runs of each process (default 11)")
parser.add_argument("--quick", action="store_true", help="skip the 4,000-car and nuScenes cases")
parser.add_argument("--write", action="store_true",
                    help="write the table into README.md and docs/speed-and-scale.md (not with --quick)")
OPTIONS = parser.parse_args()
RUNS = OPTIONS.runs
QUICK = OPTIONS.quick
BUILD = pathlib.Path(OPTIONS.build).resolve()
CLI = BUILD / "mot3d"
BENCH = BUILD / "bench" / "mot3d_bench"
DATA = pathlib.Path(os.environ.get("MOT3D_DATA", ROOT.parent / "shared" / "data")).resolve()
TMP = pathlib.Path(tempfile.mkdtemp(prefix="mot3d-whole-"))


def quiet(*cmd):
    subprocess.run([str(c) for c in cmd], check=True, stdout=subprocess.DEVNULL)


def hyperfine(cmd):
    """Median wall, mean user and system seconds of `cmd` (a list) over RUNS runs, after two warm-ups."""
    out = TMP / "hyperfine.json"
    quiet("hyperfine", "-N", "-w", "2", "-r", RUNS, "--export-json", out, " ".join(map(str, cmd)))
    r = json.loads(out.read_text())["results"][0]
    return r["median"], r["user"], r["system"]


def peak_mb(cmd):
    out = subprocess.run(["/usr/bin/time", "-f", "%M", *map(str, cmd)], check=True, capture_output=True, text=True)
    return int(out.stderr.strip().splitlines()[-1]) / 1024


def cli_tracking_seconds(cmd):
    """Median of the CLI's own `tracking_seconds` (--json) over RUNS runs."""
    seconds = []
    for k in range(RUNS):
        summary = TMP / f"summary{k}.json"
        quiet(*cmd, "--json", summary)
        seconds.append(json.loads(summary.read_text())["tracking_seconds"])
    return statistics.median(seconds)


def warm_fps(filter_regex):
    out = subprocess.run([str(BENCH), f"--benchmark_filter={filter_regex}", "--benchmark_repetitions=5",
                          "--benchmark_format=json"], check=True, capture_output=True, text=True,
                         env=dict(os.environ, MOT3D_DATA=str(DATA))).stdout
    runs = [b for b in json.loads(out)["benchmarks"] if b["run_type"] == "iteration"]
    return statistics.median(b["frames/s"] for b in runs), statistics.median(b["real_time"] for b in runs)


def main():
    if shutil.which("hyperfine") is None:
        sys.exit("whole_process.py: needs hyperfine (apt-get install -y hyperfine)")
    rows = []
    kitti = DATA / "kitti" / "detection" / "pointrcnn_Car_val"
    track = [CLI, "track", kitti, "--classes", "Car", "--preset", "kitti-2020", "--threads", "1", "--out",
             TMP / "kitti", "-q"]
    wall, user, system = hyperfine(track)
    warm, warm_ms = warm_fps("BM_TrackerKittiCarVal/0$")
    rows.append(("`mot3d track` KITTI val Car, kitti-2020, 1 thread: wall / user / system, peak",
                 f"{1000 * wall:.0f} / {1000 * user:.0f} / {1000 * system:.0f} ms, {peak_mb(track):.0f} MB",
                 f"tracking alone {warm_ms:.1f} ms ({warm:,.0f} frames/s)"))
    scenes = [(1000, 10)] + ([] if QUICK else [(4000, 40)])
    for cars, tiles in scenes:
        scene = TMP / f"dense{cars}"
        quiet(CLI, "simulate", "--out", scene, "--sequences", 1, "--frames", 100, "--cars", cars, "--tiles", tiles,
              "--pedestrians", 0, "--cyclists", 0, "--crossing-pairs", 0, "--false-positives", 5)
        for giou, preset in enumerate(["kitti-2020", "kitti-2022"]):
            cmd = [CLI, "track", scene / "detection", "--classes", "Car", "--preset", preset, "--threads", "1",
                   "--out", scene / preset, "-q"]
            cli_fps = 100 / cli_tracking_seconds(cmd)
            warm, _ = warm_fps(f"BM_TrackerDenseScene/cars:{cars}/giou:{giou}/dense:0/tiled:1$")
            rows.append((f"{cars:,} cars over {tiles} roads, {preset}: the CLI's `tracking_seconds`",
                         f"{cli_fps:,.0f} frames/s", f"{warm:,.0f} frames/s (warm is {warm / cli_fps:.2f}x)"))
    if not QUICK:
        root = TMP / "ns150"
        quiet(CLI, "simulate", "--format", "nuscenes", "--out", root, "--sequences", 150, "--cars", 17,
              "--pedestrians", 15, "--crossing-pairs", 1, "--cyclists", 5)
        annotations = len(json.loads((root / "v1.0-trainval" / "sample_annotation.json").read_text()))
        quiet(CLI, "track", "--format", "nuscenes", "--dataroot", root, root / "results_det.json", "--out",
              root / "tracks.json", "-q")
        ev = [CLI, "eval", "--format", "nuscenes", "--dataroot", root, "--results", root / "tracks.json",
              "--compat", "nuscenes-devkit", "-q"]
        for threads in (1, 2):
            cmd = ev + ["-j", threads]
            wall, user, system = hyperfine(cmd)
            rows.append((f"`mot3d eval --format nuscenes --compat nuscenes-devkit -j {threads}`, 150 scenes, "
                         f"{annotations:,} annotations: wall / user / system, peak",
                         f"{wall:.2f} / {user:.2f} / {system:.2f} s, {peak_mb(cmd):.0f} MB", ""))
    load = os.getloadavg()
    lines = [f"Measured {datetime.date.today().isoformat()} on {os.cpu_count()} cores (load average {load[0]:.2f} "
             f"{load[1]:.2f} {load[2]:.2f} at the end), Release build, medians of {RUNS} runs, by "
             f"`bench/whole_process.py{' --write' if OPTIONS.write else ''}`.", "",
             "| case | whole process / through the CLI | warm benchmark |", "|---|---|---|"]
    lines += [f"| {case} | {cold} | {warm} |" for case, cold, warm in rows]
    print("\n".join(lines))
    shutil.rmtree(TMP)
    if OPTIONS.write:
        if QUICK:
            sys.exit("whole_process.py: --write needs a full run (not --quick)")
        for page in (ROOT / "README.md", ROOT / "docs" / "speed-and-scale.md"):
            text = page.read_text()
            new, n = re.subn(r"(<!-- whole-process:begin -->\n).*?(<!-- whole-process:end -->)",
                             lambda m: m.group(1) + "\n".join(lines) + "\n" + m.group(2), text, flags=re.S)
            if n != 1:
                sys.exit(f"whole_process.py: {page} has no <!-- whole-process:begin --> ... end block")
            page.write_text(new)


if __name__ == "__main__":
    main()
