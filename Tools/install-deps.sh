#!/usr/bin/env bash
# Installs what VoxelTet needs to build and test on Debian 12 (run as root).
# - build and core tests: the first list (libnetcdf-dev brings netcdf.h and libhdf5-dev, which
#   the Exodus and XDMF + HDF5 writers need);
# - the FEM client tests (Testing/FEM): DOLFINx 0.5.2, Gmsh's Python API, meshio with netCDF4
#   for Exodus. About 170 packages (MPI, PETSc, ...; python3-dolfinx alone 144); when one
#   cannot be installed the build and the other tests still work, and cmake says which FEM
#   tests it leaves out.
#   Not installable here: python3-sfepy (it needs python3-vtk9, which conflicts with
#   python3-paraview).
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
packages=(cmake ninja-build g++ git paraview paraview-dev python3-paraview qtbase5-dev
  libcgal-dev libeigen3-dev libgtest-dev python3-numpy xvfb xauth libnetcdf-dev
  python3-scipy mricron-data libcgal-demo)
# mricron-data: the brain atlases of Testing/RealData (/usr/share/mricron/templates);
# libcgal-demo: CGAL's demo images (/usr/share/doc/libcgal-dev/data.tar.gz: skull_2.9.inr,
# liver.inr.gz), extracted into the build tree by the tests; python3-scipy: their measures.
fem_packages=(python3-dolfinx python3-gmsh python3-meshio python3-netcdf4)

missing() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}

updated=0
mapfile -t todo < <(missing "${packages[@]}")
if [ ${#todo[@]} -gt 0 ]; then
  apt-get update
  updated=1
  apt-get install -y --no-install-recommends "${todo[@]}"
fi
mapfile -t todo < <(missing "${fem_packages[@]}")
if [ ${#todo[@]} -gt 0 ]; then
  [ "$updated" = 1 ] || apt-get update
  for p in "${todo[@]}"; do # one at a time: a broken one leaves the others installed
    if ! apt-get install -y --no-install-recommends "$p"; then
      echo "install-deps: $p could not be installed; the FEM tests that need it are left out" >&2
    fi
  done
fi
