# One Google Benchmark binary with every timing suite (*_benchmark.cpp). Run it through
# scripts/bench.sh, which writes JSON with the machine-context block to results/bench/.
file(GLOB benchmark_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_benchmark.cpp)
add_executable(eqbench_benchmarks ${benchmark_sources})
target_link_libraries(eqbench_benchmarks PRIVATE eqbench_datasets eqbench_eye eqbench_equalizers eqbench_store eqbench_runner
                      eqbench_gaussian_process
                      benchmark::benchmark benchmark::benchmark_main)
# The runner's overhead benchmark starts real workers (the CLI) with a real plugin.
target_compile_definitions(eqbench_benchmarks PRIVATE EQBENCH_CLI="$<TARGET_FILE:eqbench>"
                                                      EQBENCH_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(eqbench_benchmarks eqbench eqbench_plugins)
