"""Meshes and exact adversarial rays for the tests (written here, no files needed).

Every "exact" ray below passes through its target point (a vertex or a point of an edge)
in exact real arithmetic *after* rounding to float32: origins, directions and targets are
float32 values with target = origin + t * direction exactly for a dyadic t, which the
helpers check, so the library sees precisely the ray the test reasons about."""
from fractions import Fraction

import numpy as np


def grid_box(n=4, size=1.0, offset=(0.0, 0.0, 0.0)):
    """An axis-aligned cube [-size/2, size/2]^3 + offset, each face an n x n grid of squares
    split into two triangles (dyadic coordinates: every vertex and edge point exact)."""
    verts, index, faces = [], {}, []

    def vid(p):
        key = tuple(p)
        if key not in index:
            index[key] = len(verts)
            verts.append(key)
        return index[key]

    h = size / 2
    lin = np.linspace(-h, h, n + 1)
    for axis in range(3):
        a, b = (axis + 1) % 3, (axis + 2) % 3
        for side in (-h, h):
            for i in range(n):
                for j in range(n):
                    q = []
                    for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                        p = [0.0, 0.0, 0.0]
                        p[axis], p[a], p[b] = side, lin[i + di], lin[j + dj]
                        q.append(vid(p))
                    # outward winding
                    if side < 0:
                        q = q[::-1]
                    faces += [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
    v = np.array(verts, dtype=np.float64) + np.asarray(offset, dtype=np.float64)
    return v, np.array(faces, dtype=np.int64)


def f32(a):
    return np.asarray(a, dtype=np.float32)


def exact_on_ray(o, d, t, p):
    """True when o + t*d == p exactly (Fractions) for float32 o, d, p and dyadic t."""
    return all(Fraction(float(o[k])) + Fraction(t) * Fraction(float(d[k])) == Fraction(float(p[k])) for k in range(3))


def through_points(targets, origins, t=1.0):
    """Rays from origins through targets (reached at t, dyadic), kept where float32 makes
    that exact: (origins, directions, targets) float32."""
    o, p = f32(origins), f32(targets)
    d = f32((p.astype(np.float64) - o.astype(np.float64)) / t)
    keep = np.array([exact_on_ray(o[i], d[i], t, p[i]) for i in range(len(o))], dtype=bool)
    return o[keep], d[keep], p[keep]


def edge_points(vertices, faces):
    """Midpoints of every edge whose midpoint is exact in float32 (dyadic meshes: all)."""
    v = f32(vertices).astype(np.float64)
    e = np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1)
    e = np.unique(e, axis=0)
    mid = (v[e[:, 0]] + v[e[:, 1]]) / 2
    ok = np.all(f32(mid).astype(np.float64) == mid, axis=1)
    return mid[ok]


def box_enters_interior(o, d, lo, hi):
    """Exact: does the ray o + t d (t > 0) pass through the open box (lo, hi)?"""
    tmin, tmax = Fraction(0), None
    for k in range(3):
        ok, dk, l, h = Fraction(float(o[k])), Fraction(float(d[k])), Fraction(float(lo[k])), Fraction(float(hi[k]))
        if dk == 0:
            if not (l < ok < h):
                return False
            continue
        a, b = (l - ok) / dk, (h - ok) / dk
        if a > b:
            a, b = b, a
        tmin = max(tmin, a)
        tmax = b if tmax is None else min(tmax, b)
    return tmax is None or tmin < tmax


def symmetric_vertex_rays(vertices, center):
    """For each vertex V whose mirror 2C - V is a vertex too (float32 exact): the ray from
    C - 2(V - C) along 4(V - C), which passes exactly through the mirror vertex (t = 1/4)
    and V (t = 3/4), through the centre: (origins, directions)."""
    v = f32(vertices)
    c = f32(center)
    w = (v.astype(np.float64) - c.astype(np.float64))
    exact_w = np.all(f32(w).astype(np.float64) == w, axis=1)
    mirror = f32(2 * c.astype(np.float64) - v.astype(np.float64))
    have = set(map(tuple, v.tolist()))
    keep = exact_w & np.array([tuple(m) in have for m in mirror.tolist()])
    o = f32(c.astype(np.float64) - 2 * w[keep])
    d = f32(4 * w[keep])
    good = np.array([exact_on_ray(o[i], d[i], 0.75, v[keep][i]) and exact_on_ray(o[i], d[i], 0.25, mirror[keep][i])
                     for i in range(len(o))], dtype=bool)
    return o[good], d[good]


def winding_numbers(vertices, faces, points):
    """Generalised winding number of each point (solid angles, van Oosterom & Strackee
    1983, in float64): the exact integer once rounded, for points not within rounding
    distance of the surface."""
    v = np.asarray(vertices, dtype=np.float64)[faces]
    out = np.zeros(len(points))
    for i0 in range(0, len(points), 256):
        p = np.asarray(points[i0:i0 + 256], dtype=np.float64)
        a = v[None, :, 0] - p[:, None]
        b = v[None, :, 1] - p[:, None]
        c = v[None, :, 2] - p[:, None]
        la, lb, lc = (np.linalg.norm(x, axis=2) for x in (a, b, c))
        det = np.einsum("ijk,ijk->ij", a, np.cross(b, c))
        den = la * lb * lc + np.einsum("ijk,ijk->ij", a, b) * lc + np.einsum("ijk,ijk->ij", b, c) * la \
            + np.einsum("ijk,ijk->ij", c, a) * lb
        out[i0:i0 + 256] = np.arctan2(det, den).sum(axis=1) / (2 * np.pi)
    return out


def brute_hits(vertices, faces, o, d, tnear=0.0, tfar=np.inf, eps=1e-6):
    """Every triangle ray (o, d) hits, double-precision Moller-Trumbore: (clear, unclear)
    sets of (t, face): clear hits are at least eps inside the triangle and the interval,
    unclear ones within eps of a boundary (either answer is right)."""
    v = np.asarray(vertices, dtype=np.float64)[faces]
    o = np.asarray(o, dtype=np.float64)
    d = np.asarray(d, dtype=np.float64)
    e1, e2 = v[:, 1] - v[:, 0], v[:, 2] - v[:, 0]
    p = np.cross(d, e2)
    det = (e1 * p).sum(axis=1)
    scale = np.linalg.norm(e1, axis=1) * np.linalg.norm(e2, axis=1) * np.linalg.norm(d)
    ok = np.abs(det) > 1e-9 * scale
    inv = np.where(ok, 1.0 / np.where(ok, det, 1.0), 0.0)
    s = o - v[:, 0]
    u = (s * p).sum(axis=1) * inv
    q = np.cross(s, e1)
    w = (d * q).sum(axis=1) * inv
    t = (e2 * q).sum(axis=1) * inv
    tm = eps * (np.abs(t) + 1)
    clear = ok & (u > eps) & (w > eps) & (u + w < 1 - eps) & (t > tnear + tm) & (t < tfar - tm)
    miss = ~ok | (u < -eps) | (w < -eps) | (u + w > 1 + eps) | (t < tnear - tm) | (t > tfar + tm)
    unclear = ~clear & ~miss
    return set(np.flatnonzero(clear).tolist()), set(np.flatnonzero(unclear).tolist()), t
