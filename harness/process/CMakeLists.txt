# Child processes (POSIX): a worker started in its own process group under a time and memory limit,
# and the last line of its log. Used by the runner (one worker per trial) and the plots (gnuplot).
add_library(eqbench_process STATIC src/worker_process.cpp)
target_include_directories(eqbench_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_process PRIVATE fmt::fmt)
add_library(eqbench::process ALIAS eqbench_process)
