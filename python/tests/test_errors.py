"""Bad arguments raise clear TypeError/ValueError (never crash); float32 rows are read in
place; non-finite rays follow the C API's rules."""
import math

import numpy as np
import pytest

import raysift
from raysift._scene import _Rays
from meshes import grid_box


@pytest.fixture(scope="module")
def scene():
    v, f = grid_box(2, 2.0)
    return raysift.Scene(v, f)


def test_scene_arguments():
    v, f = grid_box(2, 2.0)
    with pytest.raises(ValueError, match="vertices"):
        raysift.Scene(v[:, :2], f)
    with pytest.raises(TypeError, match="vertices"):
        raysift.Scene(v.astype(complex), f)
    with pytest.raises(TypeError, match="vertices"):
        raysift.Scene([["a", "b", "c"]], f)
    with pytest.raises(TypeError, match="faces"):
        raysift.Scene(v, f.astype(float))
    with pytest.raises(ValueError, match="faces"):
        raysift.Scene(v, f[:, :2])
    with pytest.raises(ValueError, match="outside"):
        raysift.Scene(v, np.array([[0, 1, len(v)]]))
    with pytest.raises(ValueError, match="outside"):
        raysift.Scene(v, np.array([[0, 1, -1]]))
    with pytest.raises(ValueError, match="multiple of 3"):
        raysift.Scene(v[:4])
    with pytest.raises(TypeError, match="threads"):
        raysift.Scene(v, f, threads=1.5)
    with pytest.raises(ValueError, match="threads"):
        raysift.Scene(v, f, threads=0)


def test_query_arguments(scene):
    o = np.zeros((4, 3))
    d = np.tile([1.0, 0, 0], (4, 1))
    with pytest.raises(ValueError, match="shape"):
        scene.intersect(o[:, :2], d)
    with pytest.raises(ValueError, match="differ"):
        scene.intersect(o[:3], d)
    with pytest.raises(TypeError, match="origins"):
        scene.intersect(o.astype(complex), d)
    with pytest.raises(TypeError, match="directions"):
        scene.intersect(o, d.astype(object))
    with pytest.raises(ValueError, match="tnear"):
        scene.intersect(o, d, tnear=np.zeros(3))
    with pytest.raises(ValueError, match="kernel"):
        scene.intersect(o, d, kernel="fast")
    with pytest.raises(ValueError, match="width"):
        scene.intersect(o, d, width=5)
    with pytest.raises(ValueError, match="isect"):
        scene.intersect(o, d, isect="exact")
    with pytest.raises(TypeError, match="unknown option"):
        scene.intersect(o, d, speed=3)
    with pytest.raises(ValueError, match="threads"):
        scene.occluded(o, d, threads=0)
    with pytest.raises(ValueError, match="exactly_once"):
        scene.intersect_all(o, d, isect="moller_trumbore")
    o2 = np.tile([0.0, 0.1, 0.2], (4, 1))
    assert scene.intersect_all(o2, d, isect="moller_trumbore", exactly_once=False).ray.tolist() == [0, 1, 2, 3]
    with pytest.raises(ValueError, match="max_hits"):
        scene.intersect_all(o, d, max_hits=-1)
    with pytest.raises(ValueError, match="points"):
        scene.contains(np.zeros((3, 2)))


def test_closed_scene():
    v, f = grid_box(2, 2.0)
    s = raysift.Scene(v, f)
    s.close()
    with pytest.raises(ValueError, match="closed"):
        s.intersect([[0, 0, 0]], [[1, 0, 0]])
    s.close()  # twice is fine
    with raysift.Scene(v, f) as s2:
        assert s2.occluded([[0, 0, 0]], [[1, 0, 0]]).tolist() == [True]


def test_float32_rows_read_in_place():
    o = np.zeros((10, 3), np.float32)
    d = np.ones((10, 3), np.float32)
    r = _Rays(o, d, 0.0, math.inf)
    assert np.shares_memory(r.keep[0], o) and np.shares_memory(r.keep[1], d)
    # float64 too (converted by the library as it reads), and rows of a wider array
    o64 = np.zeros((10, 4))
    r = _Rays(o64[:, :3], d.astype(np.float64), 0.0, math.inf)
    assert np.shares_memory(r.keep[0], o64)
    # a column-major array is converted once
    f = np.asfortranarray(np.zeros((10, 3), np.float32))
    r = _Rays(f, d, 0.0, math.inf)
    assert not np.shares_memory(r.keep[0], f)


def test_broadcast_and_layouts(scene):
    o = np.array([[-3.0, 0.1, 0.2]] * 5)
    d = np.array([1.0, 0, 0])
    h1 = scene.intersect(o, np.tile(d, (5, 1)))
    h2 = scene.intersect(o, d)                 # one direction for all
    h3 = scene.intersect(o[0], np.tile(d, (5, 1)))  # one origin for all
    h4 = scene.intersect(o.astype(np.float32)[::-1], d.astype(np.float32))  # negative stride
    h5 = scene.intersect(np.asfortranarray(o), d)
    for h in (h2, h3, h4, h5):
        assert np.array_equal(h.t, h1.t) and np.array_equal(h.prim, h1.prim)
    ints = scene.intersect(np.array([[-3, 0, 0]]), np.array([[1, 0, 0]]))
    assert ints.t[0] == 2.0


def test_non_finite_rays(scene):
    o = np.array([[-3, 0.1, 0.2], [np.nan, 0, 0], [-3, 0.1, 0.2], [-3, 0.1, 0.2], [-3, 0.1, 0.2], [-3, 0.1, 0.2]])
    d = np.array([[1, 0, 0], [1, 0, 0], [np.inf, 0, 0], [0, 0, 0], [1, 0, 0], [1, 0, 0]], float)
    tnear = np.array([0, 0, 0, 0, np.nan, 5])
    h = scene.intersect(o, d, tnear=tnear)
    assert h.prim.tolist()[0] >= 0 and h.prim.tolist()[1:] == [-1] * 5
    assert scene.count_crossings(o, d, tnear=tnear).tolist() == [2, 0, 0, 0, 0, 0]
    assert scene.occluded(o, d, tnear=tnear).tolist() == [True] + [False] * 5


def test_version_is_the_headers():
    """The package's version is the C library's (include/raysift.h) and pyproject's."""
    import os
    import re
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
    header = open(os.path.join(root, "include", "raysift.h")).read()
    pyproject = open(os.path.join(root, "python", "pyproject.toml")).read()
    assert re.search(r'#define RAYSIFT_VERSION "([^"]+)"', header).group(1) == raysift.__version__
    assert re.search(r'^version = "([^"]+)"', pyproject, re.M).group(1) == raysift.__version__
