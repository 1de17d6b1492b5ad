"""Builds mot3d's C++ extension with the project's own CMake build, for `pip install .`.

    pip install --no-build-isolation .        # Debian's python3 (setuptools from python3-setuptools)
    python3 -m build --no-isolation --wheel   # a wheel, with Debian's python3-build

The extension is the CMake target mot3d_python (library and bindings only: no CLI, tests or benchmarks),
configured for the interpreter running pip, in Release. Metadata lives in pyproject.toml.
"""

import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).parent.resolve()


class CMakeExtension(Extension):
    def __init__(self, name: str) -> None:
        super().__init__(name, sources=[])


class CMakeBuild(build_ext):
    def build_extension(self, ext: Extension) -> None:
        target = pathlib.Path(self.get_ext_fullpath(ext.name)).resolve()
        build_dir = pathlib.Path(self.build_temp).resolve() / "cmake"
        options = [
            "-DCMAKE_BUILD_TYPE=Release",
            f"-DPython3_EXECUTABLE={sys.executable}",
            "-DMOT3D_BUILD_PYTHON=ON",
            "-DMOT3D_BUILD_APPS=OFF",
            "-DMOT3D_BUILD_TESTS=OFF",
            "-DMOT3D_BUILD_BENCH=OFF",
            "-DMOT3D_BUILD_FUZZ=OFF",
        ]
        subprocess.run(["cmake", "-S", str(ROOT), "-B", str(build_dir), *options], check=True)
        jobs = str(os.cpu_count() or 1)
        subprocess.run(["cmake", "--build", str(build_dir), "--target", "mot3d_python", "-j", jobs], check=True)
        built = sorted((build_dir / "python" / "mot3d").glob("_mot3d*.so"))
        if not built:
            raise RuntimeError(f"the CMake build made no _mot3d extension in {build_dir / 'python' / 'mot3d'}")
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built[0], target)


setup(ext_modules=[CMakeExtension("mot3d._mot3d")], cmdclass={"build_ext": CMakeBuild})
