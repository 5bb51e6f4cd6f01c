"""ctypes bindings of include/raysift.h: the structs (field for field) and the functions.

The library is the one built beside this file by ``pip install`` (setup.py runs the
project's Makefile), or the file named by ``$RAYSIFT_LIBRARY``. ctypes releases the GIL for
the duration of every call, so traces from several Python threads run in parallel.
"""
from __future__ import annotations

import ctypes
import os
from ctypes import POINTER, c_char_p, c_double, c_float, c_int, c_size_t, c_uint, c_uint8, c_uint32, c_void_p

import numpy as np

RS_INVALID = 0xFFFFFFFF
RS_ALL_EXACTLY_ONCE = 1

STATUS_OK, STATUS_ARGUMENT, STATUS_NO_MEMORY, STATUS_TOO_LARGE = 0, 1, 2, 3
REAL_FLOAT32, REAL_FLOAT64 = 0, 1
QUERY_CLOSEST, QUERY_ANY, QUERY_ALL = 0, 1, 2

KERNELS = {"scalar": 0, "stream": 1, "packet": 2, "wide": 3, "wide_packet": 4}
ISECTS = {"watertight": 0, "moller_trumbore": 1}


class Mesh(ctypes.Structure):
    _fields_ = [("positions", POINTER(c_float)), ("vertex_count", c_size_t),
                ("indices", POINTER(c_uint32)), ("triangle_count", c_size_t)]


class BuildOptions(ctypes.Structure):
    _fields_ = [("max_leaf_size", c_uint), ("bins", c_uint), ("threads", c_uint), ("traversal_cost", c_float)]


class SceneInfo(ctypes.Structure):
    _fields_ = [("triangles", c_size_t), ("dropped_index", c_size_t), ("dropped_nonfinite", c_size_t),
                ("degenerate", c_size_t), ("bounds_min", c_float * 3), ("bounds_max", c_float * 3),
                ("scene_bytes", c_size_t), ("bvh_bytes", c_size_t), ("nodes", c_size_t), ("leaves", c_size_t),
                ("max_depth", c_uint), ("sah_cost", c_double), ("build_seconds", c_double),
                ("wide_bytes", c_size_t), ("wide_seconds", c_double), ("rebuild_seconds", c_double),
                ("held_bytes", c_size_t), ("workspace_bytes_per_ray", c_size_t), ("stream_size", c_size_t)]


class Options(ctypes.Structure):
    _fields_ = [("isect", c_int), ("robust_bounds", c_int), ("kernel", c_int), ("width", c_uint),
                ("stream_size", c_size_t), ("threads", c_uint), ("stats", c_void_p), ("single_below", c_size_t)]


class RayArrays(ctypes.Structure):
    _fields_ = [("type", c_int), ("org", c_void_p), ("dir", c_void_p), ("org_stride", ctypes.c_ssize_t),
                ("dir_stride", ctypes.c_ssize_t), ("tnear", c_void_p), ("tfar", c_void_p),
                ("tnear_stride", ctypes.c_ssize_t), ("tfar_stride", ctypes.c_ssize_t)]


class HitList(ctypes.Structure):
    _fields_ = [("hits", c_void_p), ("size", c_size_t)]


# rs_hit: the 16 bytes of an RSHITS01 record
HIT_DTYPE = np.dtype([("t", "<f4"), ("u", "<f4"), ("v", "<f4"), ("prim", "<u4")])


def _library_path() -> str:
    env = os.environ.get("RAYSIFT_LIBRARY")
    if env:
        return env
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "libraysift.so")
    if os.path.exists(here):
        return here
    raise ImportError("raysift: libraysift.so is not installed beside the package "
                      f"({here}); reinstall with `pip install ./python` from the raysift "
                      "source tree, or set RAYSIFT_LIBRARY to a built libraysift.so")


def _load() -> ctypes.CDLL:
    lib = ctypes.CDLL(_library_path())
    sig = {
        "rs_status_string": (c_char_p, [c_int]),
        "rs_build_options_default": (None, [POINTER(BuildOptions)]),
        "rs_scene_create": (c_int, [POINTER(Mesh), POINTER(BuildOptions), POINTER(c_void_p)]),
        "rs_scene_destroy": (None, [c_void_p]),
        "rs_scene_get_info": (None, [c_void_p, POINTER(SceneInfo)]),
        "rs_options_default": (None, [POINTER(Options)]),
        "rs_scene_prepare": (c_int, [c_void_p, POINTER(Options)]),
        "rs_trace_arrays": (c_int, [c_void_p, POINTER(RayArrays), c_size_t, c_int, c_size_t, c_void_p,
                                    POINTER(c_uint32), c_uint, POINTER(Options)]),
        "rs_trace_all_list_arrays": (c_int, [c_void_p, POINTER(RayArrays), c_size_t, c_size_t, POINTER(c_uint32),
                                             c_uint, POINTER(Options), POINTER(HitList)]),
        "rs_trace_arrays_shifted": (c_int, [c_void_p, POINTER(RayArrays), POINTER(c_double), c_size_t, c_int, c_size_t,
                                            c_void_p, POINTER(c_uint32), c_uint, POINTER(Options)]),
        "rs_trace_all_list_arrays_shifted": (c_int, [c_void_p, POINTER(RayArrays), POINTER(c_double), c_size_t,
                                                     c_size_t, POINTER(c_uint32), c_uint, POINTER(Options),
                                                     POINTER(HitList)]),
        "rs_hit_list_free": (None, [POINTER(HitList)]),
        "rs_hit_list_columns": (c_int, [POINTER(HitList), POINTER(c_uint32), c_size_t, c_size_t, c_void_p, c_void_p,
                                        c_void_p, c_void_p, c_void_p, POINTER(Options)]),
        "rs_trace_all_parts": (c_int, [c_void_p, POINTER(RayArrays), POINTER(c_double), c_size_t, c_size_t,
                                       POINTER(c_uint32), c_uint, POINTER(Options), POINTER(c_void_p)]),
        "rs_hit_parts_size": (c_size_t, [c_void_p]),
        "rs_hit_parts_columns": (c_int, [c_void_p, POINTER(c_uint32), c_void_p, c_void_p, c_void_p, c_void_p,
                                         c_void_p, POINTER(Options)]),
        "rs_hit_parts_free": (None, [c_void_p]),
        "rs_points_inside": (c_int, [c_void_p, POINTER(c_float), c_size_t, POINTER(c_uint8), POINTER(Options)]),
    }
    for name, (res, args) in sig.items():
        fn = getattr(lib, name)
        fn.restype = res
        fn.argtypes = args
    return lib


lib = _load()


def check(status: int, what: str) -> None:
    """Raises the Python error of a non-zero rs_status."""
    if status == STATUS_OK:
        return
    msg = f"raysift: {what}: {lib.rs_status_string(status).decode()}"
    if status == STATUS_NO_MEMORY:
        raise MemoryError(msg)
    raise ValueError(msg)
