#!/usr/bin/env bash
# Installs mot3d from a fresh build folder (one configure, as a first-time user does) into a temporary
# prefix, then configures, builds and runs a consumer that uses find_package(mot3d) and mot3d::mot3d.
#   install_test.sh SOURCE_DIR
set -euo pipefail
src=$1
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DMOT3D_BUILD_APPS=OFF -DMOT3D_BUILD_TESTS=OFF \
  -DMOT3D_BUILD_BENCH=OFF -DMOT3D_BUILD_FUZZ=OFF -DMOT3D_BUILD_PYTHON=OFF >/dev/null
cmake --build "$work/build" -j "$(nproc)" >/dev/null
cmake --install "$work/build" --prefix "$work/prefix" >/dev/null
grep -q INTERFACE_INCLUDE_DIRECTORIES "$work/prefix"/lib*/cmake/mot3d/mot3dTargets.cmake ||
  { echo "install_test: the exported target has no include directory" >&2; exit 1; }
cmake -S "$src/tests/install/consumer" -B "$work/consumer" -DCMAKE_PREFIX_PATH="$work/prefix" >/dev/null
cmake --build "$work/consumer" >/dev/null
"$work/consumer/consumer"
echo "install_test: the consumer built and ran against the installed package"
