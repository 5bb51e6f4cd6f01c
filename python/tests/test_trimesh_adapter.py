"""raysift.trimesh.RayMeshIntersector as trimesh code uses it: the same shapes and dtypes
as trimesh's own intersectors, the same answers as trimesh's pure-numpy ray_triangle
wherever that one is unambiguous, and exact where it is not."""
import numpy as np
import pytest

trimesh = pytest.importorskip("trimesh")
from trimesh.ray import ray_triangle  # noqa: E402

import raysift.trimesh  # noqa: E402
from meshes import winding_numbers  # noqa: E402


def rays(n, seed, spread=3.0):
    rng = np.random.default_rng(seed)
    o = rng.uniform(-spread, spread, (n, 3))
    d = trimesh.unitize(rng.normal(size=(n, 3)))
    return o, d


def ambiguous(mesh, o, d, eps=1e-6):
    """Rays passing within eps (barycentric) of an edge of a triangle they cross, or of the
    origin: where float32 and float64 answers may legitimately differ."""
    tri = mesh.triangles
    out = np.zeros(len(o), bool)
    for i in range(len(o)):
        e1, e2 = tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]
        p = np.cross(d[i], e2)
        det = (e1 * p).sum(1)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1 / det
            s = o[i] - tri[:, 0]
            u = (s * p).sum(1) * inv
            q = np.cross(s, e1)
            v = (d[i] * q).sum(1) * inv
            t = (e2 * q).sum(1) * inv
        near = (u > -eps) & (v > -eps) & (u + v < 1 + eps) & (t > -eps)
        clear = (u > eps) & (v > eps) & (u + v < 1 - eps) & (t > eps)
        out[i] = np.any(near & ~clear) or np.any(np.abs(det) < 1e-9)
    return out


@pytest.fixture(scope="module")
def sphere():
    return trimesh.creation.icosphere(subdivisions=2)


def test_shapes_and_dtypes_match_trimesh(sphere):
    o, d = rays(500, 1)
    ours = raysift.trimesh.RayMeshIntersector(sphere)
    ref = ray_triangle.RayMeshIntersector(sphere)
    assert ours.intersects_first(o, d).dtype == np.int64 and ours.intersects_first(o, d).shape == (500,)
    assert ours.intersects_any(o, d).dtype == bool
    for multiple in (True, False):
        a = ours.intersects_id(o, d, multiple_hits=multiple, return_locations=True)
        b = ref.intersects_id(o, d, multiple_hits=multiple, return_locations=True)
        assert len(a) == len(b) == 3
        for x, y in zip(a, b):
            assert x.dtype == y.dtype and x.ndim == y.ndim
        loc, iray, itri = ours.intersects_location(o, d, multiple_hits=multiple)
        assert loc.shape == (len(iray), 3) and len(iray) == len(itri)
    assert ours.contains_points(o).dtype == bool


def test_agrees_with_ray_triangle_where_unambiguous(sphere):
    o, d = rays(400, 2)
    amb = ambiguous(sphere, o, d)
    ours = raysift.trimesh.RayMeshIntersector(sphere)
    ref = ray_triangle.RayMeshIntersector(sphere)
    assert np.array_equal(ours.intersects_any(o, d)[~amb], ref.intersects_any(o, d)[~amb])
    assert np.array_equal(ours.intersects_first(o, d)[~amb], ref.intersects_first(o, d)[~amb])
    a_tri, a_ray, a_loc = ours.intersects_id(o, d, multiple_hits=True, return_locations=True)
    b_tri, b_ray, b_loc = ref.intersects_id(o, d, multiple_hits=True, return_locations=True)
    for i in np.flatnonzero(~amb):
        mine, theirs = a_tri[a_ray == i], b_tri[b_ray == i]
        assert sorted(mine.tolist()) == sorted(theirs.tolist())
        la, lb = a_loc[a_ray == i], b_loc[b_ray == i]
        assert np.allclose(la[np.argsort(mine)], lb[np.argsort(theirs)], atol=1e-9)
    # containment: the exact winding number (meshes.py; random points are off the surface)
    pts = np.random.default_rng(4).uniform(-1.2, 1.2, (2000, 3))
    w = winding_numbers(sphere.vertices, sphere.faces, pts)
    assert np.array_equal(ours.contains_points(pts), np.round(w) == 1)


def test_drop_in_and_exact_where_others_are_not():
    box = trimesh.creation.box(extents=[2, 2, 2])
    box.ray = raysift.trimesh.RayMeshIntersector(box)
    # from the centre through every vertex: one hit each (trimesh's test_on_vertex)
    o = np.zeros_like(box.vertices)
    assert box.ray.intersects_any(o, box.vertices).all()
    _, iray, _ = box.ray.intersects_location(o, box.vertices)
    assert (np.bincount(iray, minlength=len(o)) == 1).all()
    # along z through edges and corners (issue 2317 of trimesh): every one hits, twice
    e = np.array([[1, 0, 5], [-1, 0, 5], [0, 1, 5], [0, -1, 5], [1, 1, 5], [-1, -1, 5], [1, -1, 5], [-1, 1, 5.0]])
    dz = np.tile([0, 0, -1.0], (len(e), 1))
    assert box.ray.intersects_any(e, dz).all()
    # origin exactly on a face, scaled: the face and the opposite one (trimesh's test)
    for scale in [1e-4, 0.1, 1.0, 10, 1e4, 1e8]:
        m = trimesh.creation.box().subdivide().subdivide()
        m.apply_scale(scale)
        m.ray = raysift.trimesh.RayMeshIntersector(m, scale_to_box=False)
        tri, _ = m.ray.intersects_id([[0, 0, scale / 2]], [[0, 0, -1.0]], multiple_hits=True)
        assert len(tri) == 2, (scale, tri)
    # a cylinder's axis rays cross its caps' fan edges: exactly 2 each
    c = trimesh.creation.cylinder(radius=1.0, height=4.0, sections=32)
    c.ray = raysift.trimesh.RayMeshIntersector(c, scale_to_box=False)
    xy = np.linspace(-0.6, 0.6, 17)  # includes 0: the fans' centre vertex
    org = np.array([[x, y, -5.0] for x in xy for y in xy])
    _, iray = c.ray.intersects_id(org, np.tile([0, 0, 1.0], (len(org), 1)), multiple_hits=True)
    assert (np.bincount(iray, minlength=len(org)) == 2).all()
    # max_hits keeps the nearest; trimesh's order (depth, then ray)
    tri, iray = c.ray.intersects_id(org, np.tile([0, 0, 1.0], (len(org), 1)), max_hits=1)
    assert np.array_equal(iray, np.arange(len(org)))
    tri2, iray2 = c.ray.intersects_id(org, np.tile([0, 0, 1.0], (len(org), 1)))
    assert np.array_equal(iray2[: len(org)], np.arange(len(org))) and np.array_equal(tri2[: len(org)], tri)


def test_far_from_origin_and_contains():
    # a mesh at UTM-like coordinates: scale_to_box's translation keeps float32 precise
    box = trimesh.creation.box(extents=[1, 1, 1])
    box.apply_translation([528980.85, 183526.1, 10.0])
    ours = raysift.trimesh.RayMeshIntersector(box)
    c = box.bounds.mean(axis=0)
    o = np.array([c + [0, 0, 0.5 + 0.01], c + [0, 0, 0.5 - 0.01]])
    d = np.array([[0, 0, 1.0], [0, 0, 1.0]])
    assert ours.intersects_any(o, d).tolist() == [False, True]
    assert ours.contains_points([c, c + [0.6, 0, 0]]).tolist() == [True, False]
    # trimesh's mesh.contains goes through mesh.ray
    box.ray = ours
    assert box.contains([c]).tolist() == [True]


def test_mesh_change_rebuilds():
    m = trimesh.creation.box()
    r = raysift.trimesh.RayMeshIntersector(m)
    assert r.intersects_any([[0, 0, -5.0]], [[0, 0, 1.0]]).tolist() == [True]
    m.apply_translation([10, 0, 0])
    assert r.intersects_any([[0, 0, -5.0]], [[0, 0, 1.0]]).tolist() == [False]


def test_empty_and_bad():
    m = trimesh.creation.box()
    r = raysift.trimesh.RayMeshIntersector(m)
    tri, ray = r.intersects_id(np.zeros((0, 3)), np.zeros((0, 3)))
    assert tri.shape == (0,) and ray.shape == (0,)
    loc, ray, tri = r.intersects_location([[0, 5.0, 0]], [[0, 1.0, 0]])
    assert loc.shape == (0, 3)
    with pytest.raises(ValueError):
        r.intersects_any([[0, 0, 0]], [[0, 0, 1], [0, 1, 0]])
    assert r.intersects_any([[0, 0, -5.0]], [[0, 0, 0.0]]).tolist() == [False]  # zero direction


def test_translation_in_the_library_is_the_copys():
    # the adapter hands its translation to the library (rs_trace_arrays_shifted): the
    # same records as tracing a translated copy of the origins, float64 then rounded
    mesh = trimesh.creation.icosphere(subdivisions=3)
    mesh.apply_translation([52898.85, -18352.1, 1000.3])
    shift = mesh.vertices.min(axis=0)
    scene = raysift.Scene(mesh.vertices - shift, mesh.faces)
    o, d = rays(4000, 7, spread=2.0)
    o = o + mesh.bounds.mean(axis=0) + 1.0 / 7.0
    a, b = scene.intersect(o - shift, d), scene.intersect(o, d, _shift=shift)
    assert (a.prim >= 0).sum() > 500
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    assert np.array_equal(scene.occluded(o - shift, d), scene.occluded(o, d, _shift=shift))
    for x, y in zip(scene.intersect_all(o - shift, d), scene.intersect_all(o, d, _shift=shift)):
        assert np.array_equal(x, y)
    o32 = o.astype(np.float32)
    a = scene.intersect((o32.astype(np.float64) - shift), d.astype(np.float32).astype(np.float64))
    b = scene.intersect(o32, d.astype(np.float32), _shift=shift)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
