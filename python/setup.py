"""Builds libraysift.so with the raysift source tree's Makefile (the directory above this
one) and ships it inside the package, so `pip install ./python` needs no manual step.
$RAYSIFT_LIBRARY: use that built library instead. $RAYSIFT_MAKE_ARGS: extra make arguments
(e.g. ARCH=x86-64-v3 for a wheel that runs on other machines; the default is -march=native)."""
import os
import shlex
import shutil
import subprocess

from setuptools import setup
from setuptools.command.build_py import build_py
from setuptools.dist import Distribution

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)


def build_library() -> str:
    given = os.environ.get("RAYSIFT_LIBRARY")
    if given:
        if not os.path.isfile(given):
            raise SystemExit(f"raysift: RAYSIFT_LIBRARY={given} is not a file")
        return given
    if not (os.path.isfile(os.path.join(ROOT, "Makefile")) and os.path.isfile(os.path.join(ROOT, "include", "raysift.h"))):
        raise SystemExit(f"raysift: the C sources are not beside this package ({ROOT}): build from a raysift "
                         "source tree, or set RAYSIFT_LIBRARY to a built libraysift.so")
    jobs = str(os.cpu_count() or 2)
    extra = shlex.split(os.environ.get("RAYSIFT_MAKE_ARGS", ""))
    build = "build"
    for a in extra:
        if a.startswith("BUILD="):
            build = a[len("BUILD="):]
    target = os.path.join(build, "libraysift.so")
    cmd = ["make", "-C", ROOT, "--no-print-directory", "-j" + jobs] + extra + [target]
    # only the library: its build needs a C compiler with OpenMP, nothing else
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
    return os.path.join(ROOT, target)


class BuildWithLibrary(build_py):
    def run(self):
        super().run()
        lib = build_library()
        dest = os.path.join(self.build_lib, "raysift", "libraysift.so")
        os.makedirs(os.path.dirname(dest), exist_ok=True)
        shutil.copyfile(lib, dest)


class BinaryDistribution(Distribution):
    """The wheel holds a compiled library: platform-specific."""

    def has_ext_modules(self):
        return True


setup(cmdclass={"build_py": BuildWithLibrary}, distclass=BinaryDistribution)
