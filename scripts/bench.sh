#!/usr/bin/env bash
# Runs the Google Benchmark suites (Release, one thread) through the CMake target benchmarks-json,
# which writes JSON with the machine context to results/bench/benchmarks.json (docs/timing.md).
#
#   scripts/bench.sh [REGEX]    # REGEX: only the benchmarks it matches (BENCHMARK_FILTER)
#
# BENCHMARK_REPETITIONS=N in the environment replaces the default of 5 repetitions.
set -euo pipefail
cd "$(dirname "$0")/.."
[[ $# -le 1 ]] || { echo "usage: scripts/bench.sh [REGEX]" >&2; exit 2; }
bash scripts/build.sh
if [[ $# -eq 1 ]]; then export BENCHMARK_FILTER=$1; fi
cmake --build "${EQBENCH_BUILD_DIR:-build}" --target benchmarks-json
