#!/usr/bin/env bash
# The test command: the format check, the build, every unit/integration test with CTest, then the
# fuzz targets.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh   # the Debian packages, clang-format among them
bash scripts/format.sh  # the C++ files match .clang-format (seconds; scripts/format.sh --fix rewrites them)
bash scripts/build.sh
BUILD_DIR=${EQBENCH_BUILD_DIR:-build}
ctest --test-dir "$BUILD_DIR" --output-on-failure -j 2 --timeout 900
bash scripts/fuzz.sh
