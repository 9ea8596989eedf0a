# Runs: the eye objective, trials and their workers, and the run loop over a run matrix.
add_library(eqbench_runner STATIC
  src/eye_objective.cpp
  src/observed_window.cpp
  src/training_set.cpp
  src/latent_objective.cpp
  src/window_objectives.cpp
  src/window_model.cpp
  src/trial.cpp
  src/deployment.cpp
  src/trial_json.cpp
  src/plugins.cpp
  src/worker.cpp
  src/code_identity.cpp
  src/folder_lock.cpp
  src/runner.cpp
  src/status.cpp
)
target_include_directories(eqbench_runner PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_runner
  PUBLIC eqbench_datasets eqbench_eye eqbench_equalizers eqbench_sdk eqbench_plugin_host eqbench_store
         eqbench_experiments eqbench_latent eqbench_process nlohmann_json::nlohmann_json
  PRIVATE eqbench_stats fmt::fmt)
add_library(eqbench::runner ALIAS eqbench_runner)
# The provenance's git revision is read from this source tree when a run starts ("-dirty" with
# local changes).
target_compile_definitions(eqbench_runner PRIVATE EQBENCH_GIT_DIR="${PROJECT_SOURCE_DIR}")
