# The statistics library: tests, effect sizes, adjustments, bootstrap, tail risk. No I/O; the
# standard library, Boost.Math (headers) and the SDK's seeded generator. docs/statistics.md.
add_library(eqbench_stats STATIC
  src/validate.cpp
  src/alternative.cpp
  src/descriptive.cpp
  src/t_test.cpp
  src/wilcoxon.cpp
  src/p_adjust.cpp
  src/effect_size.cpp
  src/bootstrap.cpp
  src/correlation.cpp
  src/clustering.cpp
  src/divergence.cpp
)
target_include_directories(eqbench_stats PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_stats PRIVATE eqbench_sdk Boost::headers)
add_library(eqbench::stats ALIAS eqbench_stats)
