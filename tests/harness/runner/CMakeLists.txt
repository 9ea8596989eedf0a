# The runner: the eye objective and trials in process; runs end to end through the CLI with
# test-only plugins (a working search, and ones that crash, hang, throw, answer NaN, exit or are killed,
# and one that answers what its option file says).
set(EQBENCH_RUNNER_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-plugins/runner)
set(runner_test_plugins)
foreach(behaviour search segfault hang throw nan exit0 exit3 exit255 sigkill hog hog_child file)
  eqbench_add_plugin(NAME runner_${behaviour} SOURCES test_plugins/runner_plugin.cpp
                     OUTPUT_DIRECTORY ${EQBENCH_RUNNER_TEST_PLUGIN_DIR})
  target_compile_definitions(runner_${behaviour}_plugin PRIVATE
    RUNNER_TEST_BEHAVIOUR="${behaviour}" RUNNER_TEST_PLUGIN_NAME="runner_${behaviour}")
  list(APPEND runner_test_plugins runner_${behaviour}_plugin)
endforeach()

# One plugin built twice, with the same name and version but different code (variant a searches,
# variant b answers the box's centre), into two folders: the code-identity tests swap them.
set(EQBENCH_RUNNER_REBUILT_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-plugins/runner-rebuilt)
foreach(variant a b)
  set(behaviour search)
  if(variant STREQUAL "b")
    set(behaviour centre)
  endif()
  eqbench_add_plugin(NAME runner_rebuilt_${variant} SOURCES test_plugins/runner_plugin.cpp
                     OUTPUT_DIRECTORY ${EQBENCH_RUNNER_REBUILT_PLUGIN_DIR}/${variant})
  set_target_properties(runner_rebuilt_${variant}_plugin PROPERTIES OUTPUT_NAME runner_rebuilt)
  target_compile_definitions(runner_rebuilt_${variant}_plugin PRIVATE
    RUNNER_TEST_BEHAVIOUR="${behaviour}" RUNNER_TEST_PLUGIN_NAME="runner_rebuilt")
  list(APPEND runner_test_plugins runner_rebuilt_${variant}_plugin)
endforeach()

eqbench_add_test(runner_tests SOURCES eye_objective_test.cpp trial_test.cpp window_model_test.cpp run_test.cpp
                 observed_window_test.cpp worker_test.cpp
                 LIBS eqbench_runner eqbench_store eqbench_datasets eqbench_eye nlohmann_json::nlohmann_json)
target_compile_definitions(runner_tests PRIVATE EQBENCH_RUNNER_TEST_PLUGIN_DIR="${EQBENCH_RUNNER_TEST_PLUGIN_DIR}"
                                                EQBENCH_RUNNER_REBUILT_PLUGIN_DIR="${EQBENCH_RUNNER_REBUILT_PLUGIN_DIR}"
                                                EQBENCH_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/test-plugins")
add_dependencies(runner_tests eqbench ${runner_test_plugins})

# The latent objective: in process on a tiny model, and every search plugin through `eqbench run`.
eqbench_add_test(latent_runner_tests SOURCES latent_objective_test.cpp latent_run_test.cpp deployment_test.cpp
                 LIBS eqbench_runner eqbench_store eqbench_latent eqbench_datasets eqbench_eye fmt::fmt
                      nlohmann_json::nlohmann_json)
add_dependencies(latent_runner_tests eqbench grid_plugin random_plugin pso_plugin ga_plugin nlopt_plugin pagmo_plugin)
