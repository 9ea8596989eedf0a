eqbench_add_test(gaussian_process_tests SOURCES gaussian_process_test.cpp LIBS eqbench_gaussian_process)
# The plugin against random search: both plugins are loaded from the build tree.
eqbench_add_test(bayesopt_plugin_tests SOURCES bayesopt_test.cpp LIBS eqbench_search_test_support)
target_compile_definitions(bayesopt_plugin_tests PRIVATE EQBENCH_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")
add_dependencies(bayesopt_plugin_tests bayesopt_plugin random_plugin)
