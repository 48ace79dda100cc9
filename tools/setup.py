"""Build hook of the omni-tools package (pyproject.toml holds the metadata).

The version is the CMake project's. The native module omni_native (built by the README's
commands into <build>/python) is copied into the package, and the build folder it came
from is recorded beside it, so the installed tools need no PYTHONPATH. The build folder is
OMNI_BUILD_DIR, else ../build next to this file.
"""
import glob
import os
import re
import shutil
import sys

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))


def version():
    try:
        with open(os.path.join(HERE, "..", "CMakeLists.txt"), encoding="utf-8") as f:
            m = re.search(r"project\(\s*omni_rbf\s+VERSION\s+([0-9.]+)", f.read())
        return m.group(1) if m else "0.0.0"
    except OSError:
        return "0.0.0"


def native_dir():
    build = os.environ.get("OMNI_BUILD_DIR") or os.path.join(HERE, "..", "build")
    return os.path.abspath(os.path.join(build, "python"))


class BuildPyWithNative(build_py):
    def run(self):
        super().run()
        target = os.path.join(self.build_lib, "omni_tools")
        found = sorted(glob.glob(os.path.join(native_dir(), "omni_native*.so")))
        if not found:
            print(f"omni-tools: no omni_native in {native_dir()}: the tools will use rclpy where it is installed; "
                  "build the project first (bringup/setup.sh) to bundle the native module", file=sys.stderr)
            return
        for so in found:
            shutil.copy2(so, target)
            print(f"omni-tools: bundled {so}", file=sys.stderr)
        with open(os.path.join(target, "native_build_dir.txt"), "w", encoding="utf-8") as f:
            f.write(native_dir() + "\n")


setup(version=version(), cmdclass={"build_py": BuildPyWithNative})
