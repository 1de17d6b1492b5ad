#!/usr/bin/env bash
# Installs what is needed, builds, and runs the whole test suite (GoogleTest through ctest), with
# clang-format's check among the tests.
#   scripts/test.sh              Release build in build/
#   scripts/test.sh --sanitize   Debug build with AddressSanitizer + UndefinedBehaviorSanitizer in build-asan/
# Real-data tests read MOT3D_DATA (default ../shared/data); under CI=true missing data fails them.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh "$@"
build_dir=build
[ "${1:-}" = "--sanitize" ] && build_dir=build-asan
# The browser test's one npm package (playwright-core, which drives Debian's chromium), from its lock file.
if [ ! -d tests/browser/node_modules/playwright-core ]; then
  if ! npm ci --prefix tests/browser --no-audit --no-fund --loglevel=error; then
    [ "${CI:-}" = "true" ] && { echo "test.sh: npm ci failed: the browser test cannot run" >&2; exit 1; }
    echo "test.sh: npm ci failed: the browser test will be skipped" >&2
  fi
fi
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
export LSAN_OPTIONS=${LSAN_OPTIONS:-suppressions=$PWD/tests/lsan.supp:print_suppressions=0}
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
