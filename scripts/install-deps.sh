#!/usr/bin/env bash
# Installs the Debian packages rovbench needs to build, test and run. Idempotent: packages already
# present are left alone and apt-get is not called at all when nothing is missing.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev        # linear algebra, AutoDiff
  libboost-dev         # Boost.Odeint integrators
  libyaml-cpp-dev      # vehicle and scenario files
  libcli11-dev         # command line
  nlohmann-json3-dev   # JSON reports
  libssl-dev           # SHA-256 content hashes of benchmark suites (libcrypto)
  libxsimd-dev         # SIMD lanes of the batched plant (run-time dispatch: AVX-512, AVX2, SSE2)
  libfmt-dev           # formatting
  libmatio-dev         # MATLAB .mat output
  libslicot-dev liblapack-dev libblas-dev gfortran   # SLICOT: transmission zeros, minimal realisation
  libplplot-dev plplot-driver-cairo   # PNG plots
  libgtest-dev libgmock-dev           # unit tests
  zlib1g-dev           # the plot tests decode the PNGs they check
  libbenchmark-dev     # make bench
  clang libclang-rt-14-dev   # make asan / make fuzz: libFuzzer and clang's sanitizer runtimes
  libdlib-dev          # box-constrained QP of the thrust allocation and the MPC
  libfuzzylite-dev     # fuzzy-logic controllers (.fll rule bases)
  libalglib-dev        # QP solver of the model predictive controllers (minqp)
  pybind11-dev python3-dev python3-numpy   # the Python module
  python3-pytest python3-matplotlib python3-scipy   # its tests, the example's plots, MAT checks via scipy.io
  python3-distributed  # Monte Carlo studies on a Dask cluster
  python3-mypy         # stubgen: the Python package's .pyi stubs
  nodejs               # builds the viewer's page (npm ci, vite build); not needed to run it
  chromium             # the viewer's browser tests (driven by playwright-core)
)

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
# Debian's nodejs comes without npm (a package of its own); a nodejs from elsewhere may bundle it.
if ! command -v npm >/dev/null 2>&1 && [[ " ${missing[*]} " != *" npm "* ]]; then
  missing+=(npm)
fi

if ((${#missing[@]} == 0)); then
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -q
$SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
