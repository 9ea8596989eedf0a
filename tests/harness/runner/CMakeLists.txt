# The runner: the eye objective and trials in process; runs end to end through the CLI with
# test-only plugins (a working search, and ones that crash, hang, throw or answer NaN).
set(EQBENCH_RUNNER_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-plugins/runner)
set(runner_test_plugins)
foreach(behaviour search segfault hang throw nan)
  eqbench_add_plugin(NAME runner_${behaviour} SOURCES test_plugins/runner_plugin.cpp
                     OUTPUT_DIRECTORY ${EQBENCH_RUNNER_TEST_PLUGIN_DIR})
  target_compile_definitions(runner_${behaviour}_plugin PRIVATE
    RUNNER_TEST_BEHAVIOUR="${behaviour}" RUNNER_TEST_PLUGIN_NAME="runner_${behaviour}")
  list(APPEND runner_test_plugins runner_${behaviour}_plugin)
endforeach()

eqbench_add_test(runner_tests SOURCES eye_objective_test.cpp trial_test.cpp window_model_test.cpp run_test.cpp
                 observed_window_test.cpp
                 LIBS eqbench_runner eqbench_store eqbench_datasets eqbench_eye nlohmann_json::nlohmann_json)
target_compile_definitions(runner_tests PRIVATE EQBENCH_RUNNER_TEST_PLUGIN_DIR="${EQBENCH_RUNNER_TEST_PLUGIN_DIR}"
                                                EQBENCH_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test-plugins")
add_dependencies(runner_tests eqbench ${runner_test_plugins})

# The latent objective: in process on a tiny model, and every search plugin through `eqbench run`.
eqbench_add_test(latent_runner_tests SOURCES latent_objective_test.cpp latent_run_test.cpp deployment_test.cpp
                 LIBS eqbench_runner eqbench_store eqbench_latent eqbench_datasets eqbench_eye fmt::fmt
                      nlohmann_json::nlohmann_json)
add_dependencies(latent_runner_tests eqbench grid_plugin random_plugin pso_plugin ga_plugin nlopt_plugin pagmo_plugin)
