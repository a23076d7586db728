"""Builds the native part of the Python package with the project's own CMake build.

pyproject.toml holds the metadata; this file only adds the build step: CMake configures the
project in build/pip/ (no tests, no benchmarks), builds the extension module autowpt._autowpt
and the neural plugin, and copies both, with the shipped model, into the package, where the
module looks for them first (python/native/Module.cpp).
"""
import os
import shutil
import subprocess

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = os.path.dirname(os.path.abspath(__file__))


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        build_dir = os.path.join(ROOT, "build", "pip")
        subprocess.run(["cmake", "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release",
                        "-DAUTOWPT_BUILD_TESTS=OFF", "-DAUTOWPT_BUILD_BENCH=OFF"], check=True)
        targets = ["autowpt_python"]
        cache = open(os.path.join(build_dir, "CMakeCache.txt")).read()
        with_torch = "AUTOWPT_WITH_TORCH:BOOL=ON" in cache
        if with_torch:
            targets.append("autowpt_neural_plugin")
        subprocess.run(["cmake", "--build", build_dir, "-j", str(os.cpu_count() or 1), "--target", *targets], check=True)
        package = os.path.dirname(self.get_ext_fullpath(ext.name))
        os.makedirs(package, exist_ok=True)
        built = os.path.join(build_dir, "python", "autowpt")
        module = next(f for f in os.listdir(built) if f.startswith("_autowpt") and f.endswith(".so"))
        shutil.copy2(os.path.join(built, module), self.get_ext_fullpath(ext.name))
        if with_torch:
            shutil.copy2(os.path.join(build_dir, "src", "cli", "libautowpt_neural_plugin.so"), package)
            os.makedirs(os.path.join(package, "models"), exist_ok=True)
            shutil.copy2(os.path.join(ROOT, "models", "atom-paper", "model.pt"),
                         os.path.join(package, "models", "atom-paper.pt"))


setup(ext_modules=[Extension("autowpt._autowpt", sources=[])], cmdclass={"build_ext": CMakeBuild})
