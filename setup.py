"""pip's way in (pyproject.toml): the _innik module is built by the
project's CMake, target _innik only, and copied into the wheel."""
import os
import pathlib
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = pathlib.Path(__file__).resolve().parent


class CMakeBuild(build_ext):
    def build_extension(self, ext):
        # One level below the root as build/ is, so that ccache (with
        # CCACHE_BASEDIR) serves the library's objects from a build/ build.
        build = ROOT / "build-pip"
        # Ninja where installed: the compile commands of a Ninja build/, so
        # that ccache serves them.
        generator = ["-G", "Ninja"] if shutil.which("ninja") else []
        subprocess.check_call([
            "cmake", "-S", str(ROOT), "-B", str(build), *generator, "-DCMAKE_BUILD_TYPE=Release",
            f"-DPython3_EXECUTABLE={sys.executable}", "-DINNIK_BUILD_TESTS=OFF",
            "-DINNIK_BUILD_APPS=OFF", "-DINNIK_BUILD_BENCHMARKS=OFF", "-DINNIK_INSTALL=OFF"])
        subprocess.check_call(["cmake", "--build", str(build), "--target", "_innik",
                               "-j", os.environ.get("JOBS", str(os.cpu_count() or 1))])
        built = next((build / "python" / "innik").glob("_innik*.so"))
        target = pathlib.Path(self.get_ext_fullpath(ext.name))
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, target)


setup(ext_modules=[Extension("innik._innik", sources=[])],
      cmdclass={"build_ext": CMakeBuild},
      # Beside CMake's own build/ tree, not inside it.
      options={"build": {"build_base": "build-pip/setuptools"}})
