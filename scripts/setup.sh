#!/usr/bin/env bash
# Installs exactly the Debian 12 packages eqbench needs that are not yet installed.
# Idempotent: silent when everything is present. Works as root (or through sudo).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config git
  clang libclang-rt-14-dev            # libFuzzer + sanitizers for the fuzz targets
  clang-format                        # scripts/format.sh, the test command's format check (clang-format-14)
  libeigen3-dev libfftw3-dev
  libnlopt-cxx-dev libceres-dev libpagmo-dev
  libtorch-dev
  libopenblas0-openmp                 # LibTorch's BLAS: 3-5x faster than ATLAS's generic build, follows torch::set_num_threads
  libboost-dev libboost-filesystem-dev libboost-math-dev
  libbenchmark-dev libgtest-dev libgmock-dev
  libfmt-dev libtomlplusplus-dev nlohmann-json3-dev libcli11-dev libsqlite3-dev libssl-dev
  libcairo2-dev fonts-dejavu-core     # eye pictures and plots (PNG with text)
  gnuplot-nox                         # the report's plots (PNG and SVG from generated scripts)
  python3 python3-numpy               # scripts/docs_numbers.py and the docs tests; a test checks that numpy reads our .npy files
  python3-dev pybind11-dev            # the eqbench Python module and the Python-optimizer plugin (with python3-numpy)
  python3-pytest                      # the Python tests (CTest runs them)
  python3-optuna python3-torch        # the Python examples: Optuna's TPE as a Table I row, a PyTorch policy
  slurm-wlm munge sqlite3             # the Slurm integration test starts a single-node Slurm
)

missing=()
for pkg in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$pkg")
  fi
done
[[ ${#missing[@]} -eq 0 ]] && exit 0

SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
echo "eqbench setup: installing ${#missing[@]} Debian package(s): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "eqbench setup: done"
