include(GoogleTest)

# Where the read-only shared data lives (real Touchstone channels); tests skip when absent.
set(EQBENCH_SHARED_DIR "${PROJECT_SOURCE_DIR}/../shared" CACHE PATH "The shared/ folder beside the checkout")

# eqbench_add_test(NAME SOURCES ... LIBS ...): one GoogleTest executable registered with CTest.
function(eqbench_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    EQBENCH_SHARED_DIR="${EQBENCH_SHARED_DIR}"
    EQBENCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    EQBENCH_CLI="$<TARGET_FILE:eqbench>")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(datasets)
add_subdirectory(evaluators/eye)
add_subdirectory(evaluators/equalizers)
add_subdirectory(evaluators/latent)
add_subdirectory(harness)
add_subdirectory(harness/process)
add_subdirectory(harness/store)
add_subdirectory(harness/stats)
add_subdirectory(harness/experiments)
add_subdirectory(benchmarks)
add_subdirectory(plugins/common)
add_subdirectory(plugins/pso)
add_subdirectory(plugins/ga)
add_subdirectory(plugins/nlopt)
add_subdirectory(plugins/pagmo)
add_subdirectory(harness/sdk)
add_subdirectory(plugins/conformance)
add_subdirectory(harness/runner)
add_subdirectory(plugins/grid)
add_subdirectory(plugins/random)
add_subdirectory(plugins/model_based)
add_subdirectory(plugins/bayesopt)
add_subdirectory(harness/slurm)
add_subdirectory(harness/plots)
add_subdirectory(harness/report)
add_subdirectory(plugins/rl_common)
add_subdirectory(plugins/dr_ib_a2c)
add_subdirectory(plugins/a2c)
add_subdirectory(plugins/bayesian_a2c)
add_subdirectory(plugins/qlearning)
add_subdirectory(plugins/ddpg)
add_subdirectory(harness/python)
add_subdirectory(scripts)
add_subdirectory(docs)

# DESIGN.md's dependency arrows on the targets this build defines (the link graph CMake wrote).
add_test(NAME layering_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/layering_test.py ${CMAKE_BINARY_DIR}/link_graph.tsv)
