#!/usr/bin/env bash
# Installs every Debian 12 package greenbody's build, tests, demo and plots need.
# Idempotent: packages already present are reported and skipped; when all are
# present it does nothing (no apt-get update, no network).
#   usage: scripts/install-deps.sh [--with-peers]   (peers: CalculiX, LIGGGHTS,
#          LAMMPS for the benchmarks in bench/)
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake ccache pkg-config git
  # fem: deal.II 9.4 (PETSc, MPI, HDF5, UMFPACK) and mesh generation
  libdeal.ii-dev gmsh
  # calibrate: Ceres 2.1 (pulls Eigen, glog, gflags)
  libceres-dev libeigen3-dev
  # files: HDF5 1.10 openmpi flavour (the one deal.II links), TOML, CLI, format
  libhdf5-openmpi-dev hdf5-tools libtomlplusplus-dev libcli11-dev libfmt-dev
  # tests; clang + its runtimes for the libFuzzer targets (make fuzz)
  libgtest-dev libgmock-dev libbenchmark-dev numdiff clang-14 libclang-rt-14-dev libomp-14-dev
  # plots and report
  python3 python3-matplotlib python3-h5py python3-numpy
)
if [[ "${1:-}" == "--with-peers" ]]; then
  packages+=(calculix-ccx liggghts lammps openmpi-bin time)
fi

missing=()
for p in "${packages[@]}"; do
  if dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    :
  else
    missing+=("$p")
  fi
done

if [[ ${#missing[@]} -eq 0 ]]; then
  echo "install-deps: all ${#packages[@]} packages present, nothing to do."
  exit 0
fi

echo "install-deps: installing ${#missing[@]} package(s): ${missing[*]}"
SUDO=""
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "install-deps: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  SUDO=sudo
fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
echo "install-deps: done."
