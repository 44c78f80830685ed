"""The build step of `pip install .` (pyproject.toml): configures the project's CMake with HANDARM_PYTHON_ONLY in
build-pip/ (beside build/, so that ccache, which CMakeLists.txt uses when present, finds the objects of build/) and builds the module
_handarm for the Python that runs pip; the package handarm is python/handarm with it."""
import os
import shutil
import subprocess
import sys

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

SOURCE = os.path.dirname(os.path.abspath(__file__))
os.makedirs(os.path.join(SOURCE, "build-pip"), exist_ok=True)  # setup.cfg's egg_base must exist


class CMakeBuild(build_ext):
    def build_extension(self, extension):
        build = os.path.join(SOURCE, "build-pip")
        configure = ["cmake", "-S", SOURCE, "-B", build, "-DCMAKE_BUILD_TYPE=Release",
                     "-DHANDARM_PYTHON_ONLY=ON", f"-DPython3_EXECUTABLE={sys.executable}"]
        if shutil.which("ninja"):
            configure += ["-G", "Ninja"]
        subprocess.run(configure, check=True)
        subprocess.run(["cmake", "--build", build, "--target", "_handarm", "-j", str(os.cpu_count() or 1)], check=True)
        built = os.path.join(build, "python", "handarm", os.path.basename(self.get_ext_fullpath(extension.name)))
        target = self.get_ext_fullpath(extension.name)
        os.makedirs(os.path.dirname(target), exist_ok=True)
        shutil.copyfile(built, target)


setup(ext_modules=[Extension("handarm._handarm", sources=[])], cmdclass={"build_ext": CMakeBuild})
