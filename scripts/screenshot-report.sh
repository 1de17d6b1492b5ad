#!/usr/bin/env bash
# Renders an HTML report of `mot3d eval --report DIR` in headless Chromium and saves a PNG screenshot.
#   scripts/screenshot-report.sh REPORT_DIR OUT.png [WIDTH HEIGHT]
# Needs Debian's chromium (apt-get install -y chromium). No network is used: the page is a local file.
set -euo pipefail
dir=$(cd "$1" && pwd)
out=$2
width=${3:-1500}
height=${4:-2200}
chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking \
  --disable-component-update --disable-sync --user-data-dir="$(mktemp -d)" --hide-scrollbars \
  --window-size="$width,$height" --screenshot="$out" "file://$dir/index.html" 2>/dev/null
test -s "$out"
echo "screenshot-report: $out"
