cmake_minimum_required(VERSION 3.25)
project(eqbench VERSION 0.1.0 DESCRIPTION "Benchmark harness for DRAM-link equalizer optimizers" LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# The fuzz build (clang, libFuzzer, ASan/UBSan) compiles only the readers and their fuzz targets.
option(EQBENCH_FUZZ "Build only the libFuzzer targets of the file readers (needs clang)" OFF)

include(EqbenchDependencies)
include(EqbenchPlugin)
add_compile_options(-Wall -Wextra -Wpedantic)

if(EQBENCH_FUZZ)
  add_subdirectory(datasets)
  add_subdirectory(tests/fuzz)
  return()
endif()

add_subdirectory(datasets)
add_subdirectory(evaluators)
add_subdirectory(harness)
add_subdirectory(plugins)
# The Python package and the Python-optimizer plugin: on the harness's floor, configured after the
# plugins (the module uses their window features; the plugin joins eqbench_plugins).
add_subdirectory(harness/python)

# The targets and their links, for tests/layering_test.py (DESIGN.md's arrows).
include(EqbenchLinkGraph)
eqbench_write_link_graph(${CMAKE_BINARY_DIR}/link_graph.tsv)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
