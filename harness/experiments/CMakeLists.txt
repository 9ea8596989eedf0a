# Experiment files (TOML): parsing, validation against the installed plugins, the run matrix, and
# the experiment a run's store holds read back.
add_library(eqbench_experiments STATIC
  src/report_column_kinds.cpp
  src/report_settings.cpp
  src/toml_reader.cpp
  src/experiment.cpp
  src/run_matrix.cpp
  src/deployment_settings.cpp
  src/latent_settings.cpp
  src/stored_experiment.cpp
)
target_include_directories(eqbench_experiments PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_experiments
  PUBLIC eqbench_datasets eqbench_sdk eqbench_store nlohmann_json::nlohmann_json
  PRIVATE eqbench_equalizers eqbench_latent_core tomlplusplus::tomlplusplus fmt::fmt)
add_library(eqbench::experiments ALIAS eqbench_experiments)
