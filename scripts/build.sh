#!/usr/bin/env bash
# Configures and builds mot3d into BUILD_DIR (default build/; build-asan/ with --sanitize).
#   scripts/build.sh [--sanitize] [extra cmake -D options]
set -euo pipefail
cd "$(dirname "$0")/.."

sanitize=OFF
if [ "${1:-}" = "--sanitize" ]; then sanitize=ON; shift; fi  # the module's tests preload the sanitizer runtimes
if [ "$sanitize" = ON ]; then
  build_dir=${BUILD_DIR:-build-asan}
  build_type=Debug
else
  build_dir=${BUILD_DIR:-build}
  build_type=${BUILD_TYPE:-Release}
fi

scripts/install-deps.sh
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" -DMOT3D_SANITIZERS="$sanitize" -DMOT3D_WERROR=ON \
  -DMOT3D_BUILD_TESTS=ON -DMOT3D_BUILD_BENCH=ON -DMOT3D_BUILD_FUZZ=ON -DMOT3D_BUILD_PYTHON=ON "$@" >/dev/null
cmake --build "$build_dir" -j "$(nproc)"
