# The conformance suite over every plugin in build/plugins (and EQBENCH_PLUGIN_PATH). The plugins
# are listed when CTest runs (PRE_TEST discovery), so a plugin added later joins without a change here.
add_executable(plugin_conformance_tests conformance_test.cpp)
target_link_libraries(plugin_conformance_tests PRIVATE eqbench_plugin_host eqbench_runner GTest::gtest)
add_dependencies(plugin_conformance_tests eqbench_plugins)
# The plugin `python` needs a script and a class: the suite runs the shipped numpy random search
# (unless EQBENCH_CONFORMANCE_OPTIONS names another file).
set(conformance_options ${CMAKE_CURRENT_BINARY_DIR}/conformance_options.json)
file(GENERATE OUTPUT ${conformance_options}
     CONTENT "{\"python\": {\"script\": \"${PROJECT_SOURCE_DIR}/docs/examples/python/random_search.py\", \"class\": \"RandomSearch\"}}\n")
target_compile_definitions(plugin_conformance_tests PRIVATE EQBENCH_DEFAULT_CONFORMANCE_OPTIONS="${conformance_options}")
gtest_discover_tests(plugin_conformance_tests DISCOVERY_MODE PRE_TEST DISCOVERY_TIMEOUT 60
                     PROPERTIES ENVIRONMENT EQBENCH_PLUGIN_PATH=)

# The suite fails when it tests nothing: a copy of it away from build/plugins with an empty
# EQBENCH_PLUGIN_PATH, and the real one with a filter that names no plugin.
add_test(NAME plugin_conformance_without_plugins
         COMMAND ${CMAKE_COMMAND}
                 -DCONFORMANCE=$<TARGET_FILE:plugin_conformance_tests>
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/without_plugins
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/without_plugins_test.cmake)
