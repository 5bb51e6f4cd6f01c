"""raysift.Scene: a triangle mesh and its BVH, traced from numpy arrays (include/raysift.h).

Conventions (those of the C API, docs/robustness.md):
- Ray i is ``origins[i] + t * directions[i]`` for ``tnear < t <= tfar``; directions need not
  be unit length (t is in units of the direction given).
- Everything is traced in float32: float64 inputs are rounded to the nearest float as the
  library reads them (no copy is made of float32 or float64 arrays whose three coordinates
  are adjacent; other inputs are converted once).
- A hit gives t, the triangle's index ``prim`` (into ``faces``) and barycentrics u, v: the
  hit point is ``(1 - u - v) * A + u * B + v * C`` for the triangle's vertices A, B, C.
  A miss has ``prim == -1`` (the C API's RS_INVALID), ``t == inf``, ``u == v == 0``.
- Invalid rays (a NaN or infinite origin or direction coordinate, a zero direction, a NaN
  tnear or tfar, ``tnear >= tfar``) miss, have no hits and count 0 crossings.
- Triangles with a vertex index out of range are refused here (ValueError); triangles with
  a NaN, infinite or huge (> 2^64) coordinate are dropped by the library (never hit) and
  counted in ``Scene.info``.
"""
from __future__ import annotations

import ctypes
import math
from typing import Any, NamedTuple, Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _lib
from ._lib import lib


class Hits(NamedTuple):
    """Closest (or any) hit of each ray: arrays of length n."""
    t: NDArray[np.float32]      #: distance along the direction given; inf for a miss
    prim: NDArray[np.int64]     #: triangle index, -1 for a miss
    u: NDArray[np.float32]      #: barycentric of the triangle's second vertex (0 for a miss)
    v: NDArray[np.float32]      #: barycentric of the third vertex (0 for a miss)


class AllHits(NamedTuple):
    """Every hit of every ray: arrays of length m (the total), sorted by ray, then by t
    (hits at the same t by prim)."""
    ray: NDArray[np.int64]
    t: NDArray[np.float32]
    prim: NDArray[np.int64]
    u: NDArray[np.float32]
    v: NDArray[np.float32]


_THREADS_DEFAULT = 2  # the project's default (README): OpenMP threads per call


def _numeric(a: Any, name: str) -> np.ndarray:
    arr = np.asarray(a)
    if arr.dtype.kind not in "fiu":
        raise TypeError(f"raysift: {name} must be a real numeric array, not {arr.dtype}")
    return arr


def _vectors(a: Any, name: str) -> np.ndarray:
    """An (n, 3) or (3,) numeric array."""
    arr = _numeric(a, name)
    if not ((arr.ndim == 2 and arr.shape[1] == 3) or arr.shape == (3,)):
        raise ValueError(f"raysift: {name} must have shape (n, 3) or (3,), not {arr.shape}")
    return arr


def _as_rows(arr: np.ndarray, dtype: np.dtype) -> np.ndarray:
    """arr as dtype with its three coordinates adjacent (a copy only when it is not)."""
    if arr.dtype != dtype:
        arr = arr.astype(dtype)
    if arr.strides[-1] != dtype.itemsize:
        arr = np.ascontiguousarray(arr)
    return arr


def _span(arr: np.ndarray, n: int, dtype: np.dtype, name: str) -> tuple[np.ndarray, int]:
    """A scalar or (n,) tnear/tfar as dtype and its byte stride (0: one value for all)."""
    if arr.ndim == 0 or arr.shape == (1,):
        return np.asarray(arr, dtype=dtype).reshape(1), 0
    if arr.shape != (n,):
        raise ValueError(f"raysift: {name} must be a scalar or have shape ({n},), not {arr.shape}")
    if arr.dtype != dtype:
        arr = arr.astype(dtype)
    return arr, arr.strides[0]


class _Rays:
    """The caller's rays as rs_ray_arrays, and the arrays it points into (kept alive)."""

    def __init__(self, origins: ArrayLike, directions: ArrayLike, tnear: ArrayLike, tfar: ArrayLike,
                 shift: Optional[np.ndarray] = None):
        # shift: subtracted from every origin in double before rounding, by the library
        # (rs_trace_arrays_shifted: the trimesh adapter's translation, without a copy)
        self.shift = None if shift is None else (ctypes.c_double * 3)(*[float(x) for x in np.asarray(shift).reshape(3)])
        o = _vectors(origins, "origins")
        d = _vectors(directions, "directions")
        no = o.shape[0] if o.ndim == 2 else 1
        nd = d.shape[0] if d.ndim == 2 else 1
        if o.ndim == 2 and d.ndim == 2 and no != nd:
            raise ValueError(f"raysift: origins ({no} rays) and directions ({nd} rays) differ in length")
        n = no if o.ndim == 2 else nd
        dtype = np.dtype(np.float32) if o.dtype == np.float32 and d.dtype == np.float32 else np.dtype(np.float64)
        o, d = _as_rows(o, dtype), _as_rows(d, dtype)
        tn, sn = _span(_numeric(tnear, "tnear"), n, dtype, "tnear")
        tf, sf = _span(_numeric(tfar, "tfar"), n, dtype, "tfar")
        self.n = n
        self.keep = (o, d, tn, tf)
        self.arrays = _lib.RayArrays(
            _lib.REAL_FLOAT32 if dtype == np.float32 else _lib.REAL_FLOAT64,
            o.ctypes.data, d.ctypes.data, o.strides[0] if o.ndim == 2 else 0, d.strides[0] if d.ndim == 2 else 0,
            tn.ctypes.data, tf.ctypes.data, sn, sf)


class Scene:
    """A triangle mesh and its bounding volume hierarchy, ready to trace.

    ``Scene(vertices, faces)``: vertices (V, 3) numeric, faces (F, 3) integer indices into
    vertices (or ``faces=None``: every three vertices are a triangle). The arrays are copied
    (as float32 positions and 32-bit indices); the scene is immutable and may be traced from
    many threads at once.

    Trace keywords (every query): ``kernel`` ("wide" default, "stream", "packet",
    "wide_packet", "scalar": the same answers, docs/performance.md), ``width`` (4, 8 or 16;
    default 16 where the library was built for AVX-512, else 8), ``threads`` (default 2),
    ``isect`` ("watertight" default, or "moller_trumbore").
    """

    def __init__(self, vertices: ArrayLike, faces: Optional[ArrayLike] = None, *, threads: int = _THREADS_DEFAULT,
                 max_leaf_size: int = 0, bins: int = 0, traversal_cost: float = 0.0):
        self._ptr = None
        v = _numeric(vertices, "vertices")
        if v.ndim != 2 or v.shape[1] != 3:
            raise ValueError(f"raysift: vertices must have shape (V, 3), not {v.shape}")
        v = np.ascontiguousarray(v, dtype=np.float32)
        if faces is None:
            if v.shape[0] % 3:
                raise ValueError(f"raysift: with faces=None the vertex count ({v.shape[0]}) must be a multiple of 3")
            f = None
            ntri = v.shape[0] // 3
        else:
            f = np.asarray(faces)
            if f.dtype.kind not in "iu":
                raise TypeError(f"raysift: faces must be an integer array, not {f.dtype}")
            if f.ndim != 2 or f.shape[1] != 3:
                raise ValueError(f"raysift: faces must have shape (F, 3), not {f.shape}")
            if f.size and (f.min() < 0 or f.max() >= v.shape[0]):
                bad = int(np.argmax(((f < 0) | (f >= v.shape[0])).any(axis=1)))
                raise ValueError(f"raysift: face {bad} {f[bad].tolist()} indexes outside the {v.shape[0]} vertices")
            f = np.ascontiguousarray(f, dtype=np.uint32)
            ntri = f.shape[0]
        self._vertices, self._faces = v, f
        mesh = _lib.Mesh(v.ctypes.data_as(ctypes.POINTER(ctypes.c_float)), v.shape[0],
                         f.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32)) if f is not None else None, ntri)
        bo = _lib.BuildOptions()
        lib.rs_build_options_default(ctypes.byref(bo))
        bo.threads = _count(threads, "threads")
        bo.max_leaf_size, bo.bins, bo.traversal_cost = max_leaf_size, bins, traversal_cost
        ptr = ctypes.c_void_p()
        _lib.check(lib.rs_scene_create(ctypes.byref(mesh), ctypes.byref(bo), ctypes.byref(ptr)), "building the scene")
        self._ptr = ptr

    def close(self) -> None:
        """Frees the scene now (it is freed when collected otherwise); queries then raise."""
        if self._ptr is not None:
            lib.rs_scene_destroy(self._ptr)
            self._ptr = None

    def __del__(self) -> None:
        self.close()

    def __enter__(self) -> "Scene":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _scene(self) -> ctypes.c_void_p:
        if self._ptr is None:
            raise ValueError("raysift: the scene is closed")
        return self._ptr

    @property
    def triangle_count(self) -> int:
        """Triangles given to the constructor."""
        return self._faces.shape[0] if self._faces is not None else self._vertices.shape[0] // 3

    @property
    def info(self) -> dict[str, Any]:
        """What the scene holds (the C API's rs_scene_info, field for field)."""
        si = _lib.SceneInfo()
        lib.rs_scene_get_info(self._scene(), ctypes.byref(si))
        out = {}
        for name, _ in _lib.SceneInfo._fields_:
            val = getattr(si, name)
            out[name] = list(val) if name.startswith("bounds") else val
        return out

    # -- queries ---------------------------------------------------------------------

    def intersect(self, origins: ArrayLike, directions: ArrayLike, tnear: ArrayLike = 0.0,
                  tfar: ArrayLike = math.inf, **options: Any) -> Hits:
        """The closest hit of each ray in (tnear, tfar]: ``Hits(t, prim, u, v)``, each of
        length n (prim -1 and t inf for a miss). Hits at the same t on two triangles (a
        ray through a shared edge) give one of them."""
        rays = _Rays(origins, directions, tnear, tfar, options.pop("_shift", None))
        h = self._trace(rays, _lib.QUERY_CLOSEST, options)
        return _hits(h)

    def _intersect_prims(self, origins: ArrayLike, directions: ArrayLike, tnear: ArrayLike = 0.0,
                         tfar: ArrayLike = math.inf, **options: Any) -> NDArray[np.int64]:
        """``intersect(...).prim`` without the other columns (the trimesh adapter's
        intersects_first)."""
        rays = _Rays(origins, directions, tnear, tfar, options.pop("_shift", None))
        return _prims(self._trace(rays, _lib.QUERY_CLOSEST, options))

    def occluded(self, origins: ArrayLike, directions: ArrayLike, tnear: ArrayLike = 0.0,
                 tfar: ArrayLike = math.inf, **options: Any) -> NDArray[np.bool_]:
        """True for each ray that hits any triangle in (tnear, tfar] (always the same as
        ``intersect(...).prim >= 0``, found faster)."""
        rays = _Rays(origins, directions, tnear, tfar, options.pop("_shift", None))
        h = self._trace(rays, _lib.QUERY_ANY, options)
        return h["prim"] != _lib.RS_INVALID

    def intersect_all(self, origins: ArrayLike, directions: ArrayLike, tnear: ArrayLike = 0.0,
                      tfar: ArrayLike = math.inf, max_hits: Optional[int] = None, *, exactly_once: bool = True,
                      **options: Any) -> AllHits:
        """Every hit of every ray in (tnear, tfar]: ``AllHits(ray, t, prim, u, v)`` sorted
        by ray, then t. ``max_hits``: keep the nearest max_hits of each ray (None: all).
        ``exactly_once`` (default): a ray through an edge or vertex shared by triangles
        it crosses lists that crossing once, at one of them (a ray grazing a silhouette
        lists it 0 or 2 times); False: every triangle the watertight test hits (a
        crossing through a shared edge can be listed at each of its triangles). Both
        faces count; a triangle is listed at most once per ray."""
        rays = _Rays(origins, directions, tnear, tfar, options.pop("_shift", None))
        flags = self._all_flags(exactly_once, options)
        cap = _SIZE_MAX if max_hits is None else min(_count(max_hits, "max_hits", minimum=0), _SIZE_MAX)
        if cap == 0 or rays.n == 0:
            e = np.zeros(0, np.float32)
            return AllHits(np.zeros(0, np.int64), e, np.zeros(0, np.int64), e.copy(), e.copy())
        counts = np.zeros(rays.n, np.uint32)
        o = _options(options)
        parts = ctypes.c_void_p()
        cp = counts.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32))
        # the library keeps the records where its threads left them (a shift of None is
        # NULL: the rays as given) ...
        _lib.check(lib.rs_trace_all_parts(self._scene(), ctypes.byref(rays.arrays), rays.shift, rays.n, cap, cp,
                                          flags, ctypes.byref(o), ctypes.byref(parts)), "all hits")
        # ... and writes them straight into the columns, ray-major, each record with its
        # ray's index, in one pass of its threads (rs_hit_parts_columns); then frees them
        try:
            m = lib.rs_hit_parts_size(parts)
            ray, prim = np.empty(m, np.int64), np.empty(m, np.int64)
            t, u, v = np.empty(m, np.float32), np.empty(m, np.float32), np.empty(m, np.float32)
            _lib.check(lib.rs_hit_parts_columns(parts, cp, ray.ctypes.data, t.ctypes.data, u.ctypes.data,
                                                v.ctypes.data, prim.ctypes.data, ctypes.byref(o)), "all hits")
        finally:
            lib.rs_hit_parts_free(parts)
        return AllHits(ray, t, prim, u, v)

    def count_crossings(self, origins: ArrayLike, directions: ArrayLike, tnear: ArrayLike = 0.0,
                        tfar: ArrayLike = math.inf, *, exactly_once: bool = True,
                        **options: Any) -> NDArray[np.uint32]:
        """The number of hits of each ray in (tnear, tfar] (what intersect_all would list,
        without listing them): uint32, length n."""
        rays = _Rays(origins, directions, tnear, tfar)
        flags = self._all_flags(exactly_once, options)
        counts = np.zeros(rays.n, np.uint32)
        self._trace_all(rays, 0, None, counts, flags, options)
        return counts

    def contains(self, points: ArrayLike, **options: Any) -> NDArray[np.bool_]:
        """True for each point inside the closed mesh: the parity of the exactly-once
        crossings of the ray from the point along +x (the C API's rs_points_inside). A
        point on the surface, or within float rounding of it along +x, is classified as
        the point an infinitesimal step along +x from it; a point with a NaN or infinite
        coordinate is outside. For an open mesh the result is that parity, not a
        containment. The options choose threads and the walk (kernel, width), never the
        answer; ``isect`` is always the watertight test."""
        p = _vectors(points, "points")
        p = np.ascontiguousarray(p.reshape(-1, 3), dtype=np.float32)
        out = np.zeros(p.shape[0], np.uint8)
        o = _options(options)
        _lib.check(lib.rs_points_inside(self._scene(), p.ctypes.data_as(ctypes.POINTER(ctypes.c_float)), p.shape[0],
                                        out.ctypes.data_as(ctypes.POINTER(ctypes.c_uint8)), ctypes.byref(o)),
                   "contains")
        return out.astype(bool)

    def prepare(self, **options: Any) -> None:
        """Builds now what the first query with these options would (the wide tree of the
        width, for the wide kernels); nothing else changes."""
        o = _options(options)
        _lib.check(lib.rs_scene_prepare(self._scene(), ctypes.byref(o)), "prepare")

    # -- helpers ---------------------------------------------------------------------

    def _trace(self, rays: _Rays, query: int, options: dict[str, Any]) -> np.ndarray:
        o = _options(options)
        h = np.empty(rays.n, _lib.HIT_DTYPE)
        # (a shift of None is NULL: rs_trace_arrays itself)
        _lib.check(lib.rs_trace_arrays_shifted(self._scene(), ctypes.byref(rays.arrays), rays.shift, rays.n, query, 0,
                                               h.ctypes.data, None, 0, ctypes.byref(o)), "trace")
        return h

    def _trace_all(self, rays: _Rays, cap: int, hits: Optional[np.ndarray], counts: np.ndarray, flags: int,
                   options: dict[str, Any]) -> None:
        o = _options(options)
        _lib.check(lib.rs_trace_arrays(self._scene(), ctypes.byref(rays.arrays), rays.n, _lib.QUERY_ALL, cap,
                                       hits.ctypes.data if hits is not None else None,
                                       counts.ctypes.data_as(ctypes.POINTER(ctypes.c_uint32)), flags,
                                       ctypes.byref(o)), "all hits")

    @staticmethod
    def _all_flags(exactly_once: bool, options: dict[str, Any]) -> int:
        if exactly_once and options.get("isect", "watertight") != "watertight":
            raise ValueError("raysift: exactly_once needs isect='watertight' (pass exactly_once=False "
                             "for Moller-Trumbore)")
        return _lib.RS_ALL_EXACTLY_ONCE if exactly_once else 0


# intersect_all with max_hits=None: every hit of every ray (SIZE_MAX to the library)
_SIZE_MAX = 2 ** (8 * ctypes.sizeof(ctypes.c_size_t)) - 1


def _count(x: Any, name: str, minimum: int = 1) -> int:
    if isinstance(x, bool) or not isinstance(x, (int, np.integer)):
        raise TypeError(f"raysift: {name} must be an integer, not {type(x).__name__}")
    if x < minimum:
        raise ValueError(f"raysift: {name} must be at least {minimum}, not {x}")
    return int(x)


def _options(options: dict[str, Any]) -> _lib.Options:
    o = _lib.Options()
    lib.rs_options_default(ctypes.byref(o))
    o.threads = _THREADS_DEFAULT
    for key, val in options.items():
        if key == "kernel":
            if val not in _lib.KERNELS:
                raise ValueError(f"raysift: kernel must be one of {sorted(_lib.KERNELS)}, not {val!r}")
            o.kernel = _lib.KERNELS[val]
        elif key == "isect":
            if val not in _lib.ISECTS:
                raise ValueError(f"raysift: isect must be one of {sorted(_lib.ISECTS)}, not {val!r}")
            o.isect = _lib.ISECTS[val]
        elif key == "width":
            if isinstance(val, bool) or val not in (4, 8, 16):
                raise ValueError(f"raysift: width must be 4, 8 or 16, not {val!r}")
            o.width = int(val)
        elif key == "threads":
            o.threads = _count(val, "threads")
        else:
            raise TypeError(f"raysift: unknown option {key!r} (kernel, width, threads, isect)")
    return o


def _prims(h: np.ndarray) -> NDArray[np.int64]:
    # RS_INVALID (0xFFFFFFFF) read as int32 is -1, and every triangle index is below 2^31
    # (rs_scene_create refuses more): one conversion, no masking pass
    return h["prim"].view(np.int32).astype(np.int64)


def _hits(h: np.ndarray) -> Hits:
    return Hits(h["t"].copy(), _prims(h), h["u"].copy(), h["v"].copy())
