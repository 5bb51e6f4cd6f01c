"""The package's answers are the C library's, bit for bit: the same mesh (written as a
glb file) and rays (an RSRAYS01 file) traced by the raysift command ($RAYSIFT, else
build/raysift of the source tree), whose RSHITS01 records must equal the package's."""
import os
import subprocess

import numpy as np
import pytest

import raysift

trimesh = pytest.importorskip("trimesh")

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
CLI = os.environ.get("RAYSIFT", os.path.join(ROOT, "build", "raysift"))
pytestmark = pytest.mark.skipif(not os.access(CLI, os.X_OK), reason=f"no raysift command at {CLI}")


def write_rays(path, o, d, tnear, tfar):
    rec = np.zeros((len(o), 8), np.float32)
    rec[:, 0:3], rec[:, 3:6], rec[:, 6], rec[:, 7] = o, d, tnear, tfar
    with open(path, "wb") as f:
        f.write(b"RSRAYS01")
        f.write(np.uint64(len(o)).tobytes())
        f.write(rec.tobytes())


def read_hits(path):
    raw = open(path, "rb").read()
    assert raw[:8] == b"RSHITS01"
    n = int(np.frombuffer(raw[8:16], np.uint64)[0])
    return np.frombuffer(raw[16:], dtype=raysift._lib.HIT_DTYPE, count=n)


@pytest.mark.parametrize("kernel", ["wide", "stream", "packet", "scalar"])
def test_closest_hits_equal_the_command(tmp_path, kernel):
    m = trimesh.creation.icosphere(subdivisions=4)
    m.vertices *= 3.0
    glb = tmp_path / "mesh.glb"
    m.export(glb)
    # the mesh as the command reads it back (float32 positions, the same faces)
    back = trimesh.load(glb, force="mesh", process=False)
    assert len(back.faces) == len(m.faces)
    rng = np.random.default_rng(3)
    n = 50000
    o = rng.uniform(-4, 4, (n, 3)).astype(np.float32)
    d = rng.normal(size=(n, 3)).astype(np.float32)
    write_rays(tmp_path / "r.rays", o, d, 0.0, np.inf)
    subprocess.run([CLI, "trace", "--scene", str(glb), "--rays", str(tmp_path / "r.rays"), "--out",
                    str(tmp_path / "h.hits"), "--kernel", kernel], check=True, capture_output=True)
    want = read_hits(tmp_path / "h.hits")
    s = raysift.Scene(back.vertices, back.faces)
    h = s.intersect(o, d, kernel=kernel)
    got = np.zeros(n, raysift._lib.HIT_DTYPE)
    got["t"], got["u"], got["v"] = h.t, h.u, h.v
    got["prim"] = np.where(h.prim < 0, raysift._lib.RS_INVALID, h.prim).astype(np.uint32)
    assert got.tobytes() == want.tobytes()
    # float64 input of the same float32 rays: the same bytes
    h64 = s.intersect(o.astype(np.float64), d.astype(np.float64), kernel=kernel)
    assert np.array_equal(h64.t, h.t) and np.array_equal(h64.prim, h.prim)
