#!/usr/bin/env bash
# Remakes the README's and docs/' pictures and the README's headline table:
#   docs/fig4_kitti_test_0003.jpg  as the paper's Fig. 4: KITTI testing sequence 0003, PointRCNN Car detections
#                                  tracked with kitti-2020, frames 12, 17 and 22, camera and bird's-eye view
#   docs/bev_demo.png              a bird's-eye view of the synthetic demo
#   docs/report_demo.png           the demo's HTML report (headless chromium)
#   docs/viewer.png                the report's frame viewer, as the browser test sees it (chromium, and
#                                  npm ci --prefix tests/browser)
#   README.md's headline table     scripts/headline.py --write (needs the benchmarks: scripts/build.sh)
#   scripts/make-figures.sh [BUILD_DIR]      (ffmpeg stacks the frames)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
bin=$(cd "$build" && pwd)/mot3d
data=${MOT3D_DATA:-../shared/data}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$bin" track "$data/kitti/detection/pointrcnn_Car_test" --classes Car --out "$tmp/tracks" -q
"$bin" render --results "$tmp/tracks" --calib "$data/kitti/calib/testing" \
  --images "$data/kitti/image_02/testing" --sequences 0003 --max-frames 23 --range 25 --ahead 65 --behind 5 \
  --no-video -q --out "$tmp/render"
c="$tmp/render/0003/combined"
ffmpeg -nostdin -y -loglevel error -i "$c/000012.png" -i "$c/000017.png" -i "$c/000022.png" \
  -filter_complex "[0][1][2]vstack=inputs=3" -q:v 3 docs/fig4_kitti_test_0003.jpg
(cd "$tmp" && "$bin" demo --out demo > /dev/null)
cp "$tmp/demo/render/0000/bev/000060.png" docs/bev_demo.png
echo "make-figures: docs/fig4_kitti_test_0003.jpg docs/bev_demo.png"
scripts/screenshot-report.sh "$tmp/demo/report" docs/report_demo.png
node tests/browser/viewer_test.mjs "$bin" docs/viewer.png > /dev/null && echo "make-figures: docs/viewer.png"
scripts/headline.py "$build" --write > /dev/null && echo "make-figures: README.md's headline table"
