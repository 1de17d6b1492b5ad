#!/usr/bin/env bash
# Configures and builds mot3d into BUILD_DIR (default build/; build-asan/ with --sanitize).
#   scripts/build.sh [--sanitize] [extra cmake -D options]   everything: library, CLI, tests, benchmarks, fuzz
#                                                             targets, Python module
#   scripts/build.sh --cli                                    the library and the CLI only (scripts/demo.sh), with
#                                                             a progress line; a folder configured for everything
#                                                             stays so, and only the CLI is brought up to date
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "${1:-}" = "--cli" ]; then
  build_dir=${BUILD_DIR:-build}
  scripts/install-deps.sh --cli
  if [ ! -f "$build_dir/CMakeCache.txt" ]; then
    cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" -DMOT3D_BUILD_TESTS=OFF \
      -DMOT3D_BUILD_BENCH=OFF -DMOT3D_BUILD_FUZZ=OFF -DMOT3D_BUILD_PYTHON=OFF >/dev/null
  fi
  log="$build_dir/build-cli.log"
  # make's "[ 42%]" lines become one line rewritten in place; the whole log is shown if the build fails.
  cmake --build "$build_dir" -j "$(nproc)" --target mot3d_cli >"$log" 2>&1 </dev/null &
  pid=$!
  while kill -0 "$pid" 2>/dev/null; do
    pct=$(grep -o '^\[ *[0-9]*%\]' "$log" 2>/dev/null | tail -n 1 | tr -dc '0-9' || true)
    printf '\rbuilding the mot3d CLI (%s): %s%%  ' "$build_dir" "${pct:-0}" >&2
    sleep 1
  done
  if ! wait "$pid"; then
    printf '\n' >&2
    cat "$log" >&2
    echo "build.sh: the CLI failed to build (log: $log)" >&2
    exit 1
  fi
  printf '\rbuilding the mot3d CLI (%s): done  \n' "$build_dir" >&2
  exit 0
fi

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
