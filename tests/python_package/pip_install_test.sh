#!/usr/bin/env bash
# `pip install --no-build-isolation .` of a copy of the source tree into a temporary folder, then
# `import mot3d` from there (not from the build tree) and one tracking step: the way a Python user installs.
#   pip_install_test.sh SOURCE_DIR PYTHON
set -euo pipefail
src=$1
python=${2:-/usr/bin/python3}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mkdir "$work/src"
# The sources only: no build trees, no git metadata.
tar -C "$src" --exclude='./build*' --exclude='./.git' --exclude='*.egg-info' -cf - . | tar -C "$work/src" -xf -
"$python" -m pip install --quiet --root-user-action=ignore --no-build-isolation --no-deps --no-index --target "$work/site" "$work/src"
cd "$work"
PYTHONPATH="$work/site" "$python" - "$work/site" <<'PY'
import pathlib, sys
import numpy as np
import mot3d
site = pathlib.Path(sys.argv[1]).resolve()
assert pathlib.Path(mot3d.__file__).resolve().parent == site / "mot3d", mot3d.__file__
assert (site / "mot3d" / "__init__.pyi").exists() and (site / "mot3d" / "py.typed").exists()
t = mot3d.Tracker(preset="kitti-2020", category="Car")
r = t.update(np.array([[1.5, 1.6, 3.9, 2.0, 1.6, 20.0, 0.1]]))
assert r.ids.tolist() == [1], r.ids
print("pip_install_test: import mot3d from", site)
PY
