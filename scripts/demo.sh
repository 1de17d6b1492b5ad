#!/usr/bin/env bash
# Installs what is needed, builds, and runs the main job:
#   scripts/demo.sh                 synthetic demo (generates data, tracks it, prints a summary)
#   scripts/demo.sh DETECTIONS_DIR  tracks a folder of AB3DMOT detection files into mot3d-results/
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >/dev/null
if [ $# -eq 0 ]; then
  exec build/mot3d demo
else
  exec build/mot3d track "$@" --out "${MOT3D_OUT:-mot3d-results}"
fi
