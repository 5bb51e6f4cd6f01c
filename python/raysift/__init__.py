"""raysift: exact SIMD ray stream tracing of triangle meshes, from numpy.

    import numpy as np, raysift
    scene = raysift.Scene(vertices, faces)              # (V, 3) floats, (F, 3) ints
    hits = scene.intersect(origins, directions)         # t, prim (-1: miss), u, v
    blocked = scene.occluded(origins, directions)       # bool per ray
    every = scene.intersect_all(origins, directions)    # ray, t, prim, u, v (each crossing once)
    inside = scene.contains(points)                     # bool per point (closed meshes)

The conventions (float32 tracing, barycentrics, invalid rays) are in ``raysift.Scene``'s
module docstring; the C API they wrap is include/raysift.h. ``raysift.trimesh`` holds a
drop-in ray intersector for trimesh, loaded on first use of
``raysift.trimesh`` (no separate import needed).
"""
from typing import Any

from ._scene import AllHits, Hits, Scene

__version__ = "0.3.0"
__all__ = ["Scene", "Hits", "AllHits", "__version__"]


def __getattr__(name: str) -> Any:
    """``raysift.trimesh`` loaded on first use (PEP 562): ``import raysift`` alone does not
    load the adapter, and ``raysift.trimesh.RayMeshIntersector`` works without a separate
    ``import raysift.trimesh``."""
    if name == "trimesh":
        import importlib
        return importlib.import_module(__name__ + ".trimesh")
    raise AttributeError(f"module 'raysift' has no attribute {name!r}")
