# The comparison tables of a stored run (eqbench report): the table model and its Markdown,
# LaTeX, CSV and JSON renderers. docs/reports.md.
add_library(eqbench_report STATIC
  src/build.cpp
  src/anytime.cpp
  src/iohprofiler.cpp
  src/columns.cpp
  src/comparisons.cpp
  src/unit_bootstrap.cpp
  src/rank_stability.cpp
  src/layout.cpp
  src/markdown.cpp
  src/latex.cpp
  src/data_formats.cpp
  src/write.cpp
  src/deployment.cpp
  src/deployment_layout.cpp
)
target_include_directories(eqbench_report PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_report
  PUBLIC eqbench_store eqbench_experiments
  PRIVATE eqbench_equalizers eqbench_stats eqbench_datasets nlohmann_json::nlohmann_json fmt::fmt)
add_library(eqbench::report ALIAS eqbench_report)
