"""Runs trimesh's own ray tests (tests/test_ray.py and tests/test_ray_upstream.py of the
sdist of the installed trimesh version, from PyPI) with raysift's intersector swapped in
(conftest.py). Usage: python run.py CACHE_DIR. Exit status: pytest's."""
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile

import trimesh

HERE = os.path.dirname(os.path.abspath(__file__))
TESTS = ["test_ray.py", "test_ray_upstream.py"]


def main() -> int:
    cache = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "trimesh-sdist")
    version = trimesh.__version__
    sdist = os.path.join(cache, f"trimesh-{version}.tar.gz")
    if not os.path.exists(sdist):
        os.makedirs(cache, exist_ok=True)
        r = subprocess.run([sys.executable, "-m", "pip", "download", "-q", "--no-deps", "--no-binary", ":all:",
                            f"trimesh=={version}", "-d", cache], capture_output=True, text=True)
        if r.returncode != 0 or not os.path.exists(sdist):
            print(f"trimesh suite: could not fetch trimesh {version}'s sdist from PyPI: {r.stderr.strip()[-300:]}",
                  file=sys.stderr)
            return 1
    work = tempfile.mkdtemp(prefix="raysift-trimesh-suite-")
    try:
        with tarfile.open(sdist) as tar:
            for name in TESTS:
                member = tar.getmember(f"trimesh-{version}/tests/{name}")
                with open(os.path.join(work, name), "wb") as out:
                    out.write(tar.extractfile(member).read())
        for name in ("conftest.py", "generic.py"):
            shutil.copy(os.path.join(HERE, name), work)
        print(f"trimesh suite: trimesh {version}'s {', '.join(TESTS)} with raysift's intersector")
        return subprocess.run([sys.executable, "-m", "pytest", "-q", "-rs", "-p", "no:cacheprovider", *TESTS],
                              cwd=work).returncode
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
