"""A trimesh ray intersector on raysift: ``mesh.ray = RayMeshIntersector(mesh)``.

It has the interface of trimesh's own intersectors (``trimesh.ray.ray_pyembree`` and
``trimesh.ray.ray_triangle``): the same methods, arguments, return shapes and dtypes, and
their semantics where they are defined, exactly where those are not:

- Hits are at ``t >= 0`` along the ray (a ray whose origin lies exactly on a face reports
  that face, as trimesh's embree intersector does and trimesh's tests expect). Directions
  are traced as given (trimesh unitizes them first; which triangles a ray meets does not
  depend on its length, and rounding a unitized direction to float32 would move the ray
  off the point it was aimed at); a zero direction hits nothing.
- ``multiple_hits=True`` lists every crossing of the ray exactly once (raysift's
  exactly-once rule: a ray through an edge or vertex shared by the triangles it crosses
  lists that crossing at one of them; a ray grazing a silhouette lists it 0 or 2 times), in
  one query, instead of re-casting from offset origins (which can skip or repeat hits).
  ``max_hits`` keeps the nearest that many per ray. Results are ordered as trimesh's:
  every ray's first hit (by ray), then every second hit, and so on.
- Locations are the ray's intersection with the hit triangle's plane, in float64, as
  trimesh computes them (the triangle is raysift's exact answer; grazing rays, parallel to
  the plane, take the point at raysift's t).
- ``contains_points`` is exact parity: raysift's point containment (+x ray, exactly-once
  crossings), not trimesh's two-direction vote with a random retry.
- ``scale_to_box=True`` (the default, as trimesh's): the mesh and the rays are translated in
  float64 so the mesh's lower corner is the origin before they are rounded to float32,
  which is what keeps meshes far from the origin precise; trimesh's additional rescaling
  is not needed (raysift scales each ray by a power of two internally) and not done.
  ``scale_to_box=False``: the coordinates are rounded as given.

Queries take the keyword options of ``raysift.Scene`` (kernel, width, threads, isect) via
the constructor's ``options``. The module does not import trimesh: it reads the mesh's
``vertices`` and ``faces`` (and its hash, to rebuild when they change); ``raysift.trimesh``
loads it on first use.
"""
from __future__ import annotations

from typing import Any, Optional

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._scene import Scene

# hits at t >= 0: the C API's interval is (tnear, tfar], so tnear is the largest float
# below 0 (t = 0 and t = -0 pass; no negative float t lies above it)
_TNEAR = -np.nextafter(np.float32(0), np.float32(1))


class RayMeshIntersector:
    """trimesh's ray intersector interface on raysift (see the module docstring)."""

    def __init__(self, geometry: Any, scale_to_box: bool = True, **options: Any):
        self.mesh = geometry
        self._scale_to_box = bool(scale_to_box)
        self._options = options
        self._cached: Optional[tuple] = None

    # the scene is built on first use and rebuilt when the mesh changes (trimesh's hash)
    def _state(self) -> tuple:
        key = self.mesh.__hash__()
        if self._cached is None or self._cached[0] != key:
            v = np.asarray(self.mesh.vertices, dtype=np.float64)
            shift = v.min(axis=0) if (self._scale_to_box and len(v)) else np.zeros(3)
            faces = np.asarray(self.mesh.faces, dtype=np.int64).reshape(-1, 3)
            scene = Scene(v - shift, faces, **({"threads": self._options["threads"]}
                                               if "threads" in self._options else {}))
            tri = v[faces] if len(faces) else np.zeros((0, 3, 3))
            normals = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]) if len(faces) else np.zeros((0, 3))
            self._cached = (key, scene, shift, tri, normals)
        return self._cached

    def _rays(self, ray_origins: ArrayLike, ray_directions: ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        o = np.asanyarray(ray_origins, dtype=np.float64)
        d = np.asanyarray(ray_directions, dtype=np.float64)
        if o.shape != d.shape:
            raise ValueError("Ray origin and direction don't match!")
        if o.ndim != 2 or o.shape[1] != 3:
            if o.size == 0:
                return np.zeros((0, 3)), np.zeros((0, 3))
            raise ValueError(f"rays must be (n, 3), not {o.shape}")
        return o, d

    def intersects_first(self, ray_origins: ArrayLike, ray_directions: ArrayLike) -> NDArray[np.int64]:
        """Index of the first triangle each ray hits (t >= 0), or -1: (n,) int64."""
        o, d = self._rays(ray_origins, ray_directions)
        _, scene, shift, _, _ = self._state()
        return scene._intersect_prims(o, d, tnear=_TNEAR, _shift=shift, **self._options)

    def intersects_any(self, ray_origins: ArrayLike, ray_directions: ArrayLike) -> NDArray[np.bool_]:
        """Whether each ray hits the mesh (t >= 0): (n,) bool."""
        o, d = self._rays(ray_origins, ray_directions)
        _, scene, shift, _, _ = self._state()
        return scene.occluded(o, d, tnear=_TNEAR, _shift=shift, **self._options)

    def intersects_id(self, ray_origins: ArrayLike, ray_directions: ArrayLike, multiple_hits: bool = True,
                      max_hits: int = 100, return_locations: bool = False):
        """Triangles hit: ``(index_tri, index_ray)`` (m,) int64 each, and with
        ``return_locations`` the (m, 3) float64 hit points as a third array. With
        ``multiple_hits`` every crossing once (the nearest max_hits per ray), ordered by
        depth then ray; else each hitting ray's first hit, by ray."""
        o, d = self._rays(ray_origins, ray_directions)
        _, scene, shift, tri, normals = self._state()
        if not multiple_hits:
            h = scene.intersect(o, d, tnear=_TNEAR, _shift=shift, **self._options)
            index_ray = np.nonzero(h.prim >= 0)[0].astype(np.int64)
            index_tri = h.prim[index_ray]
            t = h.t[index_ray]
        else:
            cap = int(max_hits) if max_hits is not None else None
            if cap is not None and cap < 1:
                cap = 0
            a = scene.intersect_all(o, d, tnear=_TNEAR, max_hits=cap, exactly_once=True, _shift=shift,
                                    **self._options)
            # trimesh's order: by depth (the k-th hit of each ray), then by ray
            # (a's hits are sorted by ray: a stable sort by depth keeps rays in order)
            first = np.r_[0, np.flatnonzero(np.diff(a.ray)) + 1] if len(a.ray) else np.zeros(0, np.int64)
            depth = np.arange(len(a.ray)) - np.repeat(first, np.diff(np.r_[first, len(a.ray)]))
            order = np.argsort(depth, kind="stable")
            index_ray, index_tri, t = a.ray[order], a.prim[order], a.t[order]
        if not return_locations:
            return index_tri, index_ray
        return index_tri, index_ray, self._locations(o, d, index_ray, index_tri, t, tri, normals)

    @staticmethod
    def _locations(o, d, index_ray, index_tri, t, tri, normals) -> np.ndarray:
        """Where each ray meets its triangle's plane (float64); grazing rays: at t."""
        if len(index_ray) == 0:
            return np.zeros((0, 3), dtype=np.float64)
        oo, dd, n = o[index_ray], d[index_ray], normals[index_tri]
        num = ((tri[index_tri, 0] - oo) * n).sum(axis=1)
        den = (dd * n).sum(axis=1)
        plane = np.abs(den) > 1e-12 * np.sqrt((n * n).sum(axis=1))
        tt = t.astype(np.float64)
        tt[plane] = num[plane] / den[plane]
        return oo + dd * tt[:, None]

    def intersects_location(self, ray_origins: ArrayLike, ray_directions: ArrayLike, multiple_hits: bool = True):
        """``(locations, index_ray, index_tri)``: (m, 3) float64, (m,) int64, (m,) int64."""
        index_tri, index_ray, locations = self.intersects_id(ray_origins, ray_directions, multiple_hits=multiple_hits,
                                                             return_locations=True)
        return locations, index_ray, index_tri

    def contains_points(self, points: ArrayLike) -> NDArray[np.bool_]:
        """Whether each point is inside the (closed) mesh: (n,) bool, exact parity (see
        the module docstring; a point on the surface is classified as the point just
        beyond it along +x)."""
        p = np.asanyarray(points, dtype=np.float64)
        if p.size == 0:
            return np.zeros(0, dtype=bool)
        if p.ndim != 2 or p.shape[1] != 3:
            raise ValueError("points must be (n,3)")
        _, scene, shift, _, _ = self._state()
        return scene.contains(p - shift, **({"threads": self._options["threads"]} if "threads" in self._options else {}))

    def __getstate__(self):
        state = self.__dict__.copy()
        state["_cached"] = None
        return state

    def __copy__(self, *args):
        return RayMeshIntersector(self.mesh, scale_to_box=self._scale_to_box, **self._options)

    def __deepcopy__(self, *args):
        return self.__copy__()
