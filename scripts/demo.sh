#!/usr/bin/env bash
# Installs what the CLI needs, builds the CLI alone (a progress line on stderr), and runs the main job:
#   scripts/demo.sh                 synthetic demo in mot3d-demo/ (generates data, tracks it, evaluates it,
#                                   draws it, prints a summary)
#   scripts/demo.sh DETECTIONS_DIR  tracks a folder of AB3DMOT detection files into mot3d-results/
# Paths are taken from the folder it is run in; MOT3D_OUT names the output folder. scripts/test.sh builds
# everything else (tests, benchmarks, fuzz targets, the Python module).
set -euo pipefail
here=$PWD
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" --cli
cd "$here"
if [ $# -eq 0 ]; then
  exec "$root/build/mot3d" demo --out "${MOT3D_OUT:-mot3d-demo}"
else
  exec "$root/build/mot3d" track "$@" --out "${MOT3D_OUT:-mot3d-results}"
fi
