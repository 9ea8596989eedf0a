# Runs eqbench_benchmarks and writes its JSON (Google Benchmark's machine context plus eqbench's:
# revision, build type, compiler, CPU model, kernel, threads) to OUT. The target benchmarks-json
# runs it (tests/benchmarks/CMakeLists.txt; docs/timing.md):
#
#   cmake -DBENCHMARKS=BIN -DOUT=FILE -DSOURCE_DIR=DIR -DBUILD_TYPE=T -DCOMPILER=C -P run_benchmarks.cmake
#
# Google Benchmark's flags may be set in the environment: BENCHMARK_FILTER=BM_Eye selects suites,
# BENCHMARK_REPETITIONS=N replaces the default of 5 repetitions (aggregates only).
foreach(variable BENCHMARKS OUT SOURCE_DIR BUILD_TYPE COMPILER)
  if(NOT DEFINED ${variable})
    message(FATAL_ERROR "run_benchmarks.cmake: -D${variable}=... is required")
  endif()
endforeach()

execute_process(COMMAND git -C "${SOURCE_DIR}" rev-parse HEAD OUTPUT_VARIABLE revision
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE git_status)
if(NOT git_status EQUAL 0)
  set(revision "unknown")
else()
  # Uncommitted changes to tracked files: the numbers are not of that revision alone.
  execute_process(COMMAND git -C "${SOURCE_DIR}" status --porcelain --untracked-files=no
                  OUTPUT_VARIABLE changes ERROR_QUIET)
  if(NOT changes STREQUAL "")
    string(APPEND revision "-dirty")
  endif()
endif()

set(cpu_model "unknown")
if(EXISTS /proc/cpuinfo)
  file(STRINGS /proc/cpuinfo model_lines REGEX "^model name")
  if(model_lines)
    list(GET model_lines 0 model_line)
    string(REGEX REPLACE "^model name[ \t]*:[ \t]*" "" cpu_model "${model_line}")
  endif()
endif()
cmake_host_system_information(RESULT kernel QUERY OS_RELEASE)
cmake_host_system_information(RESULT memory_mib QUERY TOTAL_PHYSICAL_MEMORY)

# --benchmark_context takes key=value pairs separated by commas: no commas inside a value.
set(context "eqbench_revision=${revision}" "eqbench_build_type=${BUILD_TYPE}" "compiler=${COMPILER}"
            "cpu_model=${cpu_model}" "kernel=${kernel}" "memory_mib=${memory_mib}" "omp_num_threads=1")
list(TRANSFORM context REPLACE "," " ")
list(JOIN context "," context)

set(arguments --benchmark_out=${OUT} --benchmark_out_format=json --benchmark_context=${context})
if(NOT DEFINED ENV{BENCHMARK_REPETITIONS})
  list(APPEND arguments --benchmark_repetitions=5)
endif()
if(NOT DEFINED ENV{BENCHMARK_REPORT_AGGREGATES_ONLY})
  list(APPEND arguments --benchmark_report_aggregates_only=true)
endif()

get_filename_component(out_dir "${OUT}" DIRECTORY)
file(MAKE_DIRECTORY "${out_dir}")
# One thread for LibTorch and any OpenMP code, as eqbench bench and the runner's workers use.
execute_process(COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1 MKL_NUM_THREADS=1 "${BENCHMARKS}" ${arguments}
                RESULT_VARIABLE status)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "eqbench_benchmarks failed (${status}); ${OUT} may be incomplete")
endif()
message(STATUS "wrote ${OUT}")
