# One Google Benchmark binary with every timing suite (*_benchmark.cpp). Run it through
# scripts/bench.sh, which writes JSON with the machine-context block to results/bench/.
file(GLOB benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
add_executable(eqbench_benchmarks ${benchmark_sources})
# Ceres (static, through the Gaussian-process benchmarks) brings ATLAS's Fortran BLAS
# (libf77blas), which would then answer LibTorch's sgemm_/sgemv_ in this binary and time the
# latent proxy 2-3x slower than the CLI runs it (the CLI links no Ceres; its workers use OpenBLAS,
# the BLAS scripts/setup.sh installs for LibTorch). OpenBLAS is linked first so that it wins here too.
find_library(EQBENCH_OPENBLAS NAMES openblas libopenblas.so.0 REQUIRED)
# The binary calls no OpenBLAS symbol itself, so the linker's --as-needed (GCC's default here)
# would drop it: keep it NEEDED.
target_link_libraries(eqbench_benchmarks PRIVATE "-Wl,--push-state,--no-as-needed" ${EQBENCH_OPENBLAS}
                      "-Wl,--pop-state")
target_link_libraries(eqbench_benchmarks PRIVATE eqbench_datasets eqbench_eye eqbench_equalizers eqbench_store eqbench_runner
                      eqbench_gaussian_process pybind11::embed
                      benchmark::benchmark benchmark::benchmark_main)
# The runner's overhead benchmark starts real workers (eqbench-worker) with a real plugin; the
# Python benchmarks import build/python's eqbench and load the plugin `python` with a shipped script.
target_compile_definitions(eqbench_benchmarks PRIVATE EQBENCH_WORKER="$<TARGET_FILE:eqbench-worker>"
                                                      EQBENCH_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins"
                                                      EQBENCH_PYTHON_DIR="${EQBENCH_PYTHON_DIR}"
                                                      EQBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(eqbench_benchmarks eqbench-worker eqbench_plugins eqbench_python)

# cmake --build BUILD --target benchmarks-json: every suite, one thread, 5 repetitions
# (aggregates), JSON with the machine context to results/bench/benchmarks.json (docs/timing.md).
# BENCHMARK_FILTER=regex and BENCHMARK_REPETITIONS=N in the environment narrow or change the run.
set(EQBENCH_BENCHMARK_JSON "${PROJECT_SOURCE_DIR}/results/bench/benchmarks.json" CACHE FILEPATH
    "Where the benchmarks-json target writes the benchmarks' JSON")
add_custom_target(benchmarks-json
  COMMAND ${CMAKE_COMMAND} -DBENCHMARKS=$<TARGET_FILE:eqbench_benchmarks> -DOUT=${EQBENCH_BENCHMARK_JSON}
          -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_TYPE=$<IF:$<CONFIG:>,${CMAKE_BUILD_TYPE},$<CONFIG>>
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/run_benchmarks.cmake
  DEPENDS eqbench_benchmarks
  USES_TERMINAL
  COMMENT "Google Benchmark suites -> ${EQBENCH_BENCHMARK_JSON}")
