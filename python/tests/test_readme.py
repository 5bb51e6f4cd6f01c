"""The README's Python quick start, run as written: its python block, with the arrays it
leaves to the reader (origins, directions, points) defined first. A README edit that
breaks it, or a package change that breaks the README, fails here."""
import os
import re
import subprocess
import sys

import pytest

README = os.path.join(os.path.dirname(__file__), "..", "..", "README.md")


def quick_start():
    text = open(README).read()
    section = text.split("## Using it from Python", 1)
    if len(section) < 2:
        pytest.fail("README.md has no 'Using it from Python' section")
    blocks = re.findall(r"```python\n(.*?)```", section[1], re.S)
    if not blocks:
        pytest.fail("README.md's Python section has no python block")
    return blocks[0]


def test_readme_quick_start_runs_as_written():
    setup = ("import numpy as np\n"
             "rng = np.random.default_rng(7)\n"
             "origins = rng.uniform(-2, 2, (500, 3)); directions = rng.normal(size=(500, 3))\n"
             "points = rng.uniform(-1.2, 1.2, (500, 3))\n")
    # (the block reuses t and prim: after it they are intersect_all's columns.) The
    # adapter rounds the mesh and rays after a float64 translation, so its triangle can
    # differ from the scene's only for a ray within rounding of an edge; whether a ray
    # meets the sphere at all changes only for one within rounding of its silhouette,
    # which these 500 random rays are not (probability about 1e-7 each).
    check = ("\nassert ray.shape == t.shape == prim.shape == u.shape == v.shape and len(ray) > 0\n"
             "assert inside.shape == (500,) and inside.any() and not inside.all()\n"
             "first = mesh.ray.intersects_first(origins, directions)\n"
             "assert first.shape == (500,) and first.dtype == np.int64\n"
             "assert ((first >= 0) == np.isin(np.arange(500), ray)).all()\n"
             "print('quick start ok')\n")
    # a fresh interpreter: nothing imported before the README's own imports
    r = subprocess.run([sys.executable, "-c", setup + quick_start() + check], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "quick start ok" in r.stdout


def test_adapter_loads_on_first_use():
    code = ("import sys, raysift; assert 'raysift.trimesh' not in sys.modules; "
            "raysift.trimesh.RayMeshIntersector; assert 'raysift.trimesh' in sys.modules")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr


def test_unknown_attribute_raises_attribute_error():
    import raysift
    with pytest.raises(AttributeError):
        raysift.no_such_thing  # noqa: B018
