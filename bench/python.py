"""make bench, section 7: the Python package as a Python user calls it, against what Python
users have today: the embreex wheel (Embree 4, EmbreeScene.run, what trimesh uses) and
trimesh's intersectors (embreex-backed, and its pure-numpy ray_triangle), with the
exactness of each beside its speed.

usage: python bench/python.py OUT.csv OUT.md RAYSIFT RES RUNS SCENE...
  RAYSIFT: the raysift command (it writes each scene's diffuse bounce rays, RSRAYS01);
  SCENE: a scene name of scenes/*.scene (its glb loaded with trimesh; skipped, and said so,
  when the file is absent).
Speed: rays/s, median of RUNS calls on the same rays, each call as a user makes it
(float64 numpy input, defaults; raysift at its default 2 threads; EmbreeScene.run is one
thread: embreex offers no threads). Exactness: rays exactly through vertices of closed
meshes (tests' construction: the float32 ray passes through both of a centrally symmetric
pair of vertices): a correct answer hits every one (missed), and counts 2 crossings
(wrong count).
"""
import csv
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import raysift
import raysift.trimesh

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python", "tests"))
from meshes import symmetric_vertex_rays  # noqa: E402

try:
    import trimesh
    from trimesh.ray import ray_triangle
    from trimesh.ray.ray_pyembree import RayMeshIntersector as EmbreeIntersector
    from embreex import rtcore_scene
    from embreex.mesh_construction import TriangleMesh
except ImportError as e:  # the venv of tools/pyenv.sh has them
    sys.exit(f"bench/python.py: {e} (run from the venv make bench makes)")


def scene_file(name):
    spec = os.path.join(ROOT, "scenes", name + ".scene")
    if not os.path.exists(spec):
        return None
    rel = None
    for line in open(spec):
        if line.startswith("file "):
            rel = line.split(None, 1)[1].strip()
    base = os.environ.get("RAYSIFT_SCENES", os.path.join(ROOT, "..", "shared", "scenes"))
    path = os.path.join(base, rel) if rel else None
    return path if path and os.path.exists(path) else None


def read_rays(path):
    raw = np.fromfile(path, dtype=np.uint8)
    if raw[:8].tobytes() != b"RSRAYS01":
        raise SystemExit(f"{path}: not an RSRAYS01 file")
    n = int(raw[8:16].view(np.uint64)[0])
    rec = raw[16:16 + 32 * n].view(np.float32).reshape(n, 8)
    return rec[:, 0:3].astype(np.float64), rec[:, 3:6].astype(np.float64)


def interleaved(fns, runs):
    """Each fn timed `runs` times in the same rounds, every round calling each once in turn
    (forward, then backward), as rsbench-throughput times its rows: this machine's speed
    drifts over seconds, and calls timed one after another would compare different
    moments. The seconds of each fn's calls, in fns' order."""
    ts = [[] for _ in fns]
    for r in range(runs):
        for i in (range(len(fns)) if r % 2 == 0 else reversed(range(len(fns)))):
            t0 = time.perf_counter()
            fns[i]()
            ts[i].append(time.perf_counter() - t0)
    return ts


class Embreex:
    """EmbreeScene as trimesh builds it (float32 vertices, int32 indices)."""

    def __init__(self, v, f):
        self.scene = rtcore_scene.EmbreeScene()
        TriangleMesh(scene=self.scene, vertices=v.astype(np.float32), indices=f.astype(np.int32))

    def first(self, o, d):
        return self.scene.run(o.astype(np.float32), d.astype(np.float32))

    def occluded(self, o, d):
        return self.scene.run(o.astype(np.float32), d.astype(np.float32), query="OCCLUDED")


def speed_rows(name, mesh, o, d, runs, rows):
    v, f = np.asarray(mesh.vertices), np.asarray(mesh.faces)
    n = len(o)
    rs = raysift.Scene(v, f)
    rs.prepare()
    em = Embreex(v, f)
    tm_em = EmbreeIntersector(mesh)
    tm_rs = raysift.trimesh.RayMeshIntersector(mesh)
    # ray_triangle is pure numpy, and its candidate (ray, triangle) pairs from the r-tree
    # grow with rays x triangles crossed (a bench run at 1M rays on the conference ran out
    # of 24 GiB): a slice of the rays, on meshes up to 25,000 triangles only
    k = min(n, 1000)
    tm_tri = ray_triangle.RayMeshIntersector(mesh) if len(f) <= 25000 else None
    cases = [
        ("intersect (closest)", "raysift Scene.intersect", lambda: rs.intersect(o, d), n),
        ("intersect (closest)", "embreex EmbreeScene.run", lambda: em.first(o, d), n),
        ("occluded (any)", "raysift Scene.occluded", lambda: rs.occluded(o, d), n),
        ("occluded (any)", "embreex run(query=OCCLUDED)", lambda: em.occluded(o, d), n),
        ("all hits", "raysift Scene.intersect_all", lambda: rs.intersect_all(o, d), n),
        ("all hits", "trimesh (embreex) intersects_id(multiple_hits=True)",
         lambda: tm_em.intersects_id(o, d, multiple_hits=True), n),
        ("all hits", "raysift.trimesh intersects_id(multiple_hits=True)",
         lambda: tm_rs.intersects_id(o, d, multiple_hits=True), n),
    ]
    if tm_tri is not None:
        cases.append(("all hits", f"trimesh ray_triangle intersects_id (first {k} rays)",
                      lambda: tm_tri.intersects_id(o[:k], d[:k], multiple_hits=True), k))
    cases += [
        ("first hit (trimesh)", "trimesh (embreex) intersects_first", lambda: tm_em.intersects_first(o, d), n),
        ("first hit (trimesh)", "raysift.trimesh intersects_first", lambda: tm_rs.intersects_first(o, d), n),
    ]
    # every library's lazily built state (scenes, trees) built before the clock runs
    rs.intersect(o[:64], d[:64]); em.first(o[:64], d[:64]); tm_em.intersects_first(o[:64], d[:64])
    tm_rs.intersects_first(o[:64], d[:64])
    if tm_tri is not None:
        tm_tri.intersects_first(o[:64], d[:64])
    # the calls on all the rays timed against each other (interleaved); those on a slice
    # of the rays once, after them
    full = [i for i, c in enumerate(cases) if c[3] == n]
    ts = [[] for _ in cases]
    for i, t in zip(full, interleaved([cases[i][2] for i in full], runs)):
        ts[i] = t
    for i, (query, who, fn, count) in enumerate(cases):
        if count != n:
            t0 = time.perf_counter()
            fn()
            ts[i].append(time.perf_counter() - t0)
        med = float(np.median(ts[i]))
        rows.append({"scene": name, "triangles": len(f), "query": query, "library": who, "rays": count,
                     "mrays_s": count / med / 1e6, "min_s": min(ts[i]), "max_s": max(ts[i])})


def contains_rows(name, mesh, runs, rows):
    rng = np.random.default_rng(1)
    lo, hi = mesh.bounds
    pts = rng.uniform(lo, hi, (200000, 3))
    rs = raysift.Scene(mesh.vertices, mesh.faces)
    tm_em = EmbreeIntersector(mesh)
    rivals = (("raysift Scene.contains", lambda: rs.contains(pts)),
              ("trimesh (embreex) contains_points", lambda: tm_em.contains_points(pts)))
    for (who, _), t in zip(rivals, interleaved([fn for _, fn in rivals], runs)):
        rows.append({"scene": name, "triangles": len(mesh.faces), "query": "contains", "library": who,
                     "rays": len(pts), "mrays_s": len(pts) / float(np.median(t)) / 1e6, "min_s": min(t),
                     "max_s": max(t)})


def exactness_rows(name, mesh, exact_rows):
    o, d = symmetric_vertex_rays(mesh.vertices.astype(np.float32), mesh.bounds.mean(axis=0).astype(np.float32))
    if len(o) == 0:
        return
    o, d = o.astype(np.float64), d.astype(np.float64)
    em = Embreex(mesh.vertices, mesh.faces)
    rs = raysift.Scene(mesh.vertices, mesh.faces)
    tm_em = EmbreeIntersector(mesh)
    tm_rs = raysift.trimesh.RayMeshIntersector(mesh)
    tm_tri = ray_triangle.RayMeshIntersector(mesh)
    # ray_triangle's multiple hits on these rays (through the centre) takes gigabytes for
    # thousands of rays: its first 500 only
    kt = min(len(o), 500)

    def count_of(index_ray, m=len(o)):
        return np.bincount(index_ray, minlength=m)

    table = [
        ("embreex EmbreeScene.run", (em.first(o, d) < 0).sum(), None),
        ("raysift Scene.intersect / count_crossings", (rs.intersect(o, d).prim < 0).sum(),
         (rs.count_crossings(o, d) != 2).sum()),
        ("trimesh (embreex) intersector", (~tm_em.intersects_any(o, d)).sum(),
         (count_of(tm_em.intersects_id(o, d, multiple_hits=True)[1]) != 2).sum()),
        (f"trimesh ray_triangle (first {kt} rays)", (~tm_tri.intersects_any(o[:kt], d[:kt])).sum(),
         (count_of(tm_tri.intersects_id(o[:kt], d[:kt], multiple_hits=True)[1], kt) != 2).sum()),
        ("raysift.trimesh intersector", (~tm_rs.intersects_any(o, d)).sum(),
         (count_of(tm_rs.intersects_id(o, d, multiple_hits=True)[1]) != 2).sum()),
    ]
    for who, missed, wrong in table:
        exact_rows.append({"mesh": name, "triangles": len(mesh.faces), "rays": len(o), "library": who,
                           "missed": int(missed), "wrong_count": "" if wrong is None else int(wrong)})


def main():
    out_csv, out_md, cli, res, runs = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4]), int(sys.argv[5])
    names = sys.argv[6:]
    rows, exact_rows, notes = [], [], []
    tmp = tempfile.mkdtemp(prefix="raysift-pybench-")
    for name in names:
        path = scene_file(name)
        if path is None:
            notes.append(f"{name}: scene file absent, skipped")
            continue
        mesh = trimesh.load(path, force="mesh", process=False)
        rays = os.path.join(tmp, name + ".rays")
        subprocess.run([cli, "rays", "--scene", name, "--kind", "diffuse", "--res", str(res), "--out", rays],
                       check=True, capture_output=True)
        o, d = read_rays(rays)
        os.remove(rays)
        speed_rows(name, mesh, o, d, runs, rows)
    # trimesh's own primitives: closed meshes, rays through the centre; speed, containment
    # and exactness
    small = res <= 128  # the quick bench (make test): smaller primitives
    sub = 3 if small else 5
    prims = [(f"icosphere({sub})", trimesh.creation.icosphere(subdivisions=sub)),
             ("uv_sphere(64)", trimesh.creation.uv_sphere(count=[64, 64])),
             ("box.subdivide(4)", trimesh.creation.box().subdivide().subdivide().subdivide().subdivide()),
             ("cylinder(64)", trimesh.creation.cylinder(radius=1, height=2, sections=64))]
    rng = np.random.default_rng(2)
    nprim = max(10000, res * res // 4)
    for name, mesh in prims:
        o = rng.uniform(-2, 2, (nprim, 3))
        d = rng.normal(size=(nprim, 3))
        speed_rows(name, mesh, o, d, runs, rows)
        contains_rows(name, mesh, runs, rows)
        exactness_rows(name, mesh, exact_rows)
    with open(out_csv, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(out_md, "w") as fh:
        fh.write(f"Python {sys.version.split()[0]}, numpy {np.__version__}, trimesh {trimesh.__version__}, "
                 f"embreex (Embree 4) as installed by tools/pyenv.sh; raysift {raysift.__version__} (2 threads). "
                 f"Rays: the scenes' diffuse bounce rays at {res}x{res} (`raysift rays --kind diffuse`), random rays "
                 f"for trimesh's primitives; median of {runs} calls (min..max seconds), a scene's calls timed in the same rounds, in turn; ray_triangle and the one-call rows "
                 "on fewer rays, once. " + " ".join(notes) + "\n\n")
        fh.write("| scene | triangles | query | library | rays | Mrays/s | s (min..max) | raysift's speed-up |\n")
        fh.write("|---|---|---|---|---|---|---|---|\n")
        best = {}
        for r in rows:
            if r["library"].startswith("raysift"):
                best[(r["scene"], r["query"])] = max(best.get((r["scene"], r["query"]), 0), r["mrays_s"])
        for r in rows:
            up = ""
            if not r["library"].startswith("raysift") and (r["scene"], r["query"]) in best:
                up = f"{best[(r['scene'], r['query'])] / r['mrays_s']:.1f}x"
            fh.write(f"| {r['scene']} | {r['triangles']:,} | {r['query']} | {r['library']} | {r['rays']:,} | "
                     f"{r['mrays_s']:.3g} | {r['min_s']:.3f}..{r['max_s']:.3f} | {up} |\n")
        fh.write("\nExactness: rays exactly through both vertices of a centrally symmetric pair of each closed "
                 "mesh (float32 exact, `python/tests/meshes.py`); every one must hit (missed: it did not), and "
                 "crosses the surface exactly twice (wrong count: the number of hits listed was not 2).\n\n")
        fh.write("| mesh | triangles | rays | library | missed | wrong count |\n|---|---|---|---|---|---|\n")
        for r in exact_rows:
            fh.write(f"| {r['mesh']} | {r['triangles']:,} | {r['rays']:,} | {r['library']} | {r['missed']} | "
                     f"{r['wrong_count']} |\n")


if __name__ == "__main__":
    main()
