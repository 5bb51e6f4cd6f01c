#!/bin/sh
# Installs the Debian packages raysift needs, only those missing; silent when none are.
# Build: gcc, Embree, OpenImageIO, GLM, tinygltf, nlohmann-json (a .gltf pre-pass), tinyobjloader;
# tests: perl's prove; bench: gnuplot (plots; make test runs the quick bench too); Open MPI.
# Usage: tools/deps.sh (the argument, if any, is ignored: one list serves every target).
set -eu
pkgs="gcc g++ make libembree-dev libopenimageio-dev libglm-dev libtinygltf-dev libtinyobjloader-dev nlohmann-json3-dev pkg-config perl gnuplot-nox"
# the Python package's tests and bench: a venv (packages from PyPI, tools/pyenv.sh)
pkgs="$pkgs python3 python3-venv"
# raysift-mpi (make test-mpi, the bench's distributed section): Open MPI
pkgs="$pkgs libopenmpi-dev openmpi-bin"
# fuzzing (make fuzz, part of make test): clang with its libFuzzer runtime
pkgs="$pkgs clang-14 libclang-rt-14-dev"
missing=""
for p in $pkgs; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $p"
  fi
done
[ -z "$missing" ] && exit 0
echo "raysift: installing missing Debian packages:$missing"
if [ "$(id -u)" -eq 0 ]; then SUDO=""; elif command -v sudo >/dev/null 2>&1; then SUDO="sudo"; else
  echo "raysift: need root (or sudo) to install:$missing" >&2; exit 1; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq >/dev/null
# shellcheck disable=SC2086
$SUDO apt-get install -y -qq --no-install-recommends $missing >/dev/null
echo "raysift: installed:$missing"
