#!/usr/bin/env bash
# Remakes the README's pictures of tracks: docs/fig4_kitti_test_0003.jpg (as the paper's Fig. 4: KITTI
# testing sequence 0003, PointRCNN Car detections tracked with kitti-2020, frames 12, 17 and 22, camera and
# bird's-eye view side by side) and docs/bev_demo.png (a bird's-eye view of the synthetic demo).
#   scripts/make-figures.sh [BUILD_DIR]      (needs ffmpeg to stack the frames: apt-get install -y ffmpeg)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
data=${MOT3D_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$build/mot3d" track "$data/kitti/detection/pointrcnn_Car_test" --classes Car --out "$tmp/tracks" -q
"$build/mot3d" render --results "$tmp/tracks" --calib "$data/kitti/calib/testing" \
  --images "$data/kitti/image_02/testing" --sequences 0003 --max-frames 23 --range 25 --ahead 65 --behind 5 \
  --no-video -q --out "$tmp/render"
c="$tmp/render/0003/combined"
ffmpeg -nostdin -y -loglevel error -i "$c/000012.png" -i "$c/000017.png" -i "$c/000022.png" \
  -filter_complex "[0][1][2]vstack=inputs=3" -q:v 3 docs/fig4_kitti_test_0003.jpg
"$build/mot3d" demo --out "$tmp/demo" > /dev/null
cp "$tmp/demo/render/0000/bev/000060.png" docs/bev_demo.png
echo "make-figures: docs/fig4_kitti_test_0003.jpg docs/bev_demo.png"
# The report's frame viewer, as the browser test sees it (needs chromium and npm ci --prefix tests/browser).
node tests/browser/viewer_test.mjs "$build/mot3d" docs/viewer.png > /dev/null && echo "make-figures: docs/viewer.png"
