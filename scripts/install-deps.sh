#!/usr/bin/env bash
# Installs the Debian packages mot3d builds with (only those missing; apt-get update only if needed).
#   scripts/install-deps.sh         everything: the library, the CLI, tests, benchmarks, Python module, browser test
#   scripts/install-deps.sh --cli   what the library and the CLI alone need, ffmpeg for videos (scripts/demo.sh)
set -euo pipefail

packages=(
  cmake g++ make pkg-config
  libeigen3-dev libcli11-dev libyaml-cpp-dev nlohmann-json3-dev libsimdjson-dev libfmt-dev libcairo2-dev libpng-dev
  libprotobuf-dev protobuf-compiler
  ffmpeg
)
[ "${1:-}" = "--cli" ] || packages+=(
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-dev python3-numpy python3-pytest pybind11-dev python3-distributed python3-matplotlib
  python3-pip python3-setuptools python3-wheel
  clang-format
  chromium nodejs
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

sudo=""
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "install-deps: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
  sudo="sudo"
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
