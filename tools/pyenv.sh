#!/bin/sh
# The venv the Python package's tests and bench run in (make test-python, make bench):
# created with python3 -m venv if missing, and given from PyPI the packages below when it
# lacks them; silent when all is there. Usage: tools/pyenv.sh VENV_DIR
set -eu
venv=$1
# numpy: the package's one dependency; pytest; trimesh (+ rtree for its ray_triangle,
# manifold3d for its booleans) for the adapter's tests and trimesh's own ray tests;
# embreex: Embree 4 as trimesh uses it, the bench's yardstick
reqs="numpy pytest trimesh rtree manifold3d embreex"
stamp="$venv/.raysift-requirements"
if [ ! -x "$venv/bin/python" ]; then
  python3 -m venv "$venv" || { echo "raysift: cannot create a venv at $venv (python3 -m venv; Debian: python3-venv)" >&2; exit 1; }
fi
if [ "$(cat "$stamp" 2>/dev/null)" != "$reqs" ]; then
  echo "raysift: installing into $venv from PyPI: $reqs"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check $reqs
  echo "$reqs" > "$stamp"
fi
