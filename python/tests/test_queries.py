"""raysift.Scene's queries against double-precision brute force, and exactly-once counts on
rays aimed exactly at shared edges and vertices of closed meshes (meshes.py)."""
import math

import numpy as np
import pytest

import raysift
from meshes import (box_enters_interior, brute_hits, edge_points, grid_box, symmetric_vertex_rays, through_points,
                    winding_numbers)

trimesh = pytest.importorskip("trimesh")


def random_rays(n, lo, hi, seed):
    rng = np.random.default_rng(seed)
    o = rng.uniform(lo, hi, (n, 3))
    d = rng.normal(size=(n, 3))
    return o, d


@pytest.fixture(scope="module")
def ico():
    m = trimesh.creation.icosphere(subdivisions=2)
    return m.vertices, m.faces


def test_intersect_matches_brute_force(ico):
    v, f = ico
    s = raysift.Scene(v, f)
    o, d = random_rays(300, -2, 2, 1)
    h = s.intersect(o, d)
    # the float32 rays the library traces
    o32, d32 = o.astype(np.float32), d.astype(np.float32)
    bad = 0
    for i in range(len(o)):
        clear, unclear, t = brute_hits(v.astype(np.float32), f, o32[i], d32[i])
        cand = clear | unclear
        if not cand:
            bad += h.prim[i] != -1
            continue
        tmin = min(t[k] for k in cand)
        if clear and min(t[k] for k in clear) <= tmin + 1e-6 * (abs(tmin) + 1) and not unclear:
            # a clear nearest hit: the same triangle (or one at the same t), t within 1e-5
            best = min(clear, key=lambda k: t[k])
            bad += not (h.prim[i] == best or abs(t[h.prim[i]] - t[best]) <= 1e-6 * (abs(t[best]) + 1))
            bad += abs(h.t[i] - t[best]) > 1e-5 * (abs(t[best]) + 1)
    assert bad == 0


def test_hits_conventions(ico):
    v, f = ico
    s = raysift.Scene(v, f)
    o, d = random_rays(2000, -2, 2, 2)
    h = s.intersect(o, d)
    assert h.t.dtype == np.float32 and h.u.dtype == np.float32 and h.prim.dtype == np.int64
    miss = h.prim == -1
    assert np.all(np.isinf(h.t[miss])) and np.all(h.u[miss] == 0) and np.all(h.v[miss] == 0)
    hit = ~miss
    assert hit.any() and miss.any()
    # the point from u, v is the point at t, to float32 precision
    tri = v[f[h.prim[hit]]]
    uu, vv = h.u[hit].astype(np.float64)[:, None], h.v[hit].astype(np.float64)[:, None]
    p_bary = (1 - uu - vv) * tri[:, 0] + uu * tri[:, 1] + vv * tri[:, 2]
    p_ray = o[hit] + h.t[hit].astype(np.float64)[:, None] * d[hit]
    assert np.max(np.abs(p_bary - p_ray)) < 1e-4
    # occluded agrees with intersect; tfar cuts
    assert np.array_equal(s.occluded(o, d), hit)
    h2 = s.intersect(o, d, tfar=h.t * 0.5)
    assert np.all(h2.prim[hit] == -1) or np.all(h2.t[hit & (h2.prim >= 0)] <= h.t[hit & (h2.prim >= 0)] * 0.5)
    # per-ray tnear beyond the first hit finds a later one or none
    h3 = s.intersect(o, d, tnear=np.where(hit, h.t, 0).astype(np.float64))
    later = h3.prim >= 0
    assert np.all(h3.t[later] > np.where(hit, h.t, 0)[later])


def test_intersect_all_matches_brute_force(ico):
    v, f = ico
    s = raysift.Scene(v, f)
    o, d = random_rays(300, -2, 2, 3)
    for exactly_once in (True, False):
        a = s.intersect_all(o, d, exactly_once=exactly_once)
        assert np.all(np.diff(a.ray) >= 0)
        o32, d32 = o.astype(np.float32), d.astype(np.float32)
        bad = 0
        for i in range(len(o)):
            mine = a.prim[a.ray == i]
            ts = a.t[a.ray == i]
            assert np.all(np.diff(ts) >= 0)
            clear, unclear, t = brute_hits(v.astype(np.float32), f, o32[i], d32[i])
            got = set(mine.tolist())
            bad += len(got) != len(mine)              # a triangle at most once
            bad += not clear <= got                   # every clear hit listed
            bad += not got <= (clear | unclear)       # nothing that clearly misses
            for k, tk in zip(mine, ts):
                bad += abs(tk - t[k]) > 1e-5 * (abs(t[k]) + 1)
        assert bad == 0
    # max_hits keeps the nearest; counts are the full totals
    full = s.intersect_all(o, d)
    cut = s.intersect_all(o, d, max_hits=1)
    first = np.r_[True, np.diff(full.ray) != 0]
    assert np.array_equal(cut.ray, full.ray[first]) and np.array_equal(cut.prim, full.prim[first])
    c = s.count_crossings(o, d)
    assert np.array_equal(c, np.bincount(full.ray, minlength=len(o)).astype(np.uint32))
    # the first hit listed is intersect's
    h = s.intersect(o, d)
    assert np.array_equal(h.t[cut.ray], cut.t)


def parity_checks(v, f, o, d, expect):
    """Exactly-once counts for rays (expect: 'two' from outside through the interior,
    'one' from inside, 'even' from outside)."""
    s = raysift.Scene(v, f)
    c = s.count_crossings(o, d).astype(np.int64)
    plain = s.count_crossings(o, d, exactly_once=False).astype(np.int64)
    if expect == "two":
        wrong = c != 2
    elif expect == "one":
        wrong = c != 1
    else:
        wrong = c % 2 != 0
    return int(wrong.sum()), int((plain != c).sum())


@pytest.mark.parametrize("offset", [0.0, 1e4, 1e6])
def test_exactly_once_grid_box(offset):
    v, f = grid_box(4, 2.0, (offset, offset, offset))
    lo, hi = v.min(axis=0), v.max(axis=0)
    targets = np.concatenate([v, edge_points(v, f)])
    rng = np.random.default_rng(5)
    # origins outside, on a dyadic grid so the directions are exact
    centre = np.float64(offset)
    origins = centre + np.round(rng.uniform(-8, 8, (len(targets), 3)) * 4) / 4
    origins[:, 0] = centre - 3 - np.round(rng.uniform(0, 4, len(targets)) * 4) / 4  # outside in x
    o, d, _ = through_points(targets, origins, t=1.0)
    assert len(o) > 0.9 * len(targets)
    s = raysift.Scene(v, f)
    c = s.count_crossings(o, d).astype(np.int64)
    enters = np.array([box_enters_interior(o[i], d[i], lo, hi) for i in range(len(o))])
    # from outside: twice when the ray passes through the solid, 0 or 2 when it only grazes
    assert np.all(c[enters] == 2), np.flatnonzero(c[enters] != 2)
    assert np.all((c[~enters] == 0) | (c[~enters] == 2))
    # from the centre through every vertex and edge point: once
    o2, d2, _ = through_points(targets, np.tile([centre] * 3, (len(targets), 1)), t=1.0)
    assert len(o2) == len(targets)
    assert np.all(s.count_crossings(o2, d2) == 1)
    # the plain test counts some of these more than once (what the rule is for)
    plain = s.count_crossings(o2, d2, exactly_once=False)
    assert np.any(plain > 1)


@pytest.mark.parametrize("scale,offset", [(1.0, 0.0), (1000.0, 1e4), (1000.0, 1e6)])
@pytest.mark.parametrize("kind", ["icosphere", "uv_sphere"])
def test_exactly_once_spheres(kind, scale, offset):
    m = trimesh.creation.icosphere(subdivisions=3) if kind == "icosphere" else trimesh.creation.uv_sphere(count=[32, 32])
    v32 = (m.vertices * scale + offset).astype(np.float32)
    c = np.float32(offset)
    o, d = symmetric_vertex_rays(v32, [c, c, c])
    assert len(o) > len(v32) // 4
    s = raysift.Scene(v32, m.faces)
    counts = s.count_crossings(o, d)
    assert np.all(counts == 2), (np.bincount(counts), len(o))
    # from the centre through each vertex: once
    w = v32.astype(np.float64) - np.float64(c)
    oc = np.tile(np.array([c, c, c], np.float32), (len(v32), 1))
    exact = np.all(w.astype(np.float32).astype(np.float64) == w, axis=1)
    assert np.all(s.count_crossings(oc[exact], w[exact].astype(np.float32)) == 1)


def test_contains_matches_winding_number():
    m = trimesh.creation.icosphere(subdivisions=2)
    v, f = m.vertices, m.faces
    s = raysift.Scene(v, f)
    rng = np.random.default_rng(7)
    pts = rng.uniform(-1.3, 1.3, (3000, 3))
    w = winding_numbers(v.astype(np.float32), f, pts.astype(np.float32))
    # points whose winding number is clear (not within rounding of the surface)
    clear = np.abs(w - np.round(w)) < 1e-6
    assert clear.mean() > 0.99
    got = s.contains(pts)
    assert np.array_equal(got[clear], np.round(w[clear]) == 1)


def test_contains_adversarial_grid_box():
    # points whose +x ray runs exactly through vertices and along edges of the grid box
    v, f = grid_box(4, 2.0)
    s = raysift.Scene(v, f)
    ys = np.linspace(-1.25, 1.25, 11)  # includes the grid lines -1, -0.5, 0, ... and beyond
    xs = np.array([-3.0, -1.25, -0.75, -0.3, 0.0, 0.6, 0.9, 1.5])
    pts = np.array([[x, y, z] for x in xs for y in ys for z in ys])
    w = winding_numbers(v, f, pts)
    # the winding number is an integer off the surface (on it the formula gives halves,
    # or 1 on an edge between coplanar triangles): the surface is where max |coord| = 1
    on_surface = np.max(np.abs(pts), axis=1) == 1
    assert np.all(np.abs(w[~on_surface] - np.round(w[~on_surface])) < 1e-9)
    inside_exact = np.all(np.abs(pts) < 1, axis=1)
    assert np.array_equal(np.round(w[~on_surface]) == 1, inside_exact[~on_surface])
    got = s.contains(pts)
    assert np.array_equal(got[~on_surface], inside_exact[~on_surface])
    # on the faces x = -1 and x = +1 (|y|, |z| < 1): the point a step along +x from them
    yz = np.array([[y, z] for y in ys for z in ys if abs(y) < 1 and abs(z) < 1])
    left = np.column_stack([-np.ones(len(yz)), yz])
    right = np.column_stack([np.ones(len(yz)), yz])
    assert s.contains(left).all() and not s.contains(right).any()


def test_contains_cavity_and_far():
    outer, fo = grid_box(2, 2.0)
    inner, fi = grid_box(2, 0.5)
    v = np.concatenate([outer, inner])
    f = np.concatenate([fo, fi[:, ::-1] + len(outer)])  # the cavity's faces point inwards
    s = raysift.Scene(v, f)
    pts = np.array([[0, 0, 0], [0.5, 0.5, 0.5], [0.9, 0, 0], [2, 0, 0], [0.1, 0.1, 0.1], [-0.6, 0, 0]], float)
    assert s.contains(pts).tolist() == [False, True, True, False, False, True]
    assert s.contains(np.array([[np.nan, 0, 0], [np.inf, 0, 0]])).tolist() == [False, False]


def test_scene_info_and_soup():
    v, f = grid_box(2, 2.0)
    tri = v[f].reshape(-1, 3)
    s1, s2 = raysift.Scene(v, f), raysift.Scene(tri)
    assert s1.info["triangles"] == s2.info["triangles"] == len(f)
    o, d = random_rays(500, -2, 2, 9)
    h1, h2 = s1.intersect(o, d), s2.intersect(o, d)
    assert np.array_equal(h1.prim, h2.prim) and np.array_equal(h1.t, h2.t)
    # non-finite vertices: triangles dropped, counted
    vb = v.copy()
    vb[0] = np.nan
    s3 = raysift.Scene(vb, f)
    assert s3.info["dropped_nonfinite"] == int(np.any(f == 0, axis=1).sum())


@pytest.mark.parametrize("kernel", ["scalar", "stream", "packet", "wide", "wide_packet"])
@pytest.mark.parametrize("width", [4, 8, 16])
def test_every_kernel_same_answers(kernel, width, ico):
    v, f = ico
    s = raysift.Scene(v, f)
    o, d = random_rays(3000, -2, 2, 11)
    ref = s.intersect(o, d, kernel="scalar")
    h = s.intersect(o, d, kernel=kernel, width=width, threads=1)
    assert np.array_equal(h.prim, ref.prim) and np.array_equal(h.t, ref.t)
    assert np.array_equal(s.occluded(o, d, kernel=kernel, width=width), ref.prim >= 0)


def test_empty_inputs():
    v, f = grid_box(2, 2.0)
    s = raysift.Scene(v, f)
    z = np.zeros((0, 3))
    assert s.intersect(z, z).prim.shape == (0,)
    assert s.occluded(z, z).shape == (0,)
    assert s.intersect_all(z, z).ray.shape == (0,)
    assert s.count_crossings(z, z).shape == (0,)
    assert s.contains(z).shape == (0,)
    e = raysift.Scene(np.zeros((0, 3)), np.zeros((0, 3), int))
    assert e.intersect([[0, 0, 0]], [[1, 0, 0]]).prim.tolist() == [-1]
    assert math.isinf(e.intersect([[0, 0, 0]], [[1, 0, 0]]).t[0])
