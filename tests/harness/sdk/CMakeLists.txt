# The plugin SDK and its loader: options, objective, RNG and adapter in process; loading and
# refusing real plugins; `eqbench list`; and a plugin built out of tree against the installed SDK.

# Test-only plugins, each in its own folder so that a test puts exactly the ones it wants on the path.
set(EQBENCH_TEST_PLUGIN_DIR ${CMAKE_BINARY_DIR}/test-plugins)
foreach(plugin wrong_abi bad_schema faulty)
  eqbench_add_plugin(NAME ${plugin} SOURCES test_plugins/${plugin}.cpp OUTPUT_DIRECTORY ${EQBENCH_TEST_PLUGIN_DIR}/${plugin})
endforeach()
add_library(not_a_plugin MODULE test_plugins/not_a_plugin.cpp)
set_target_properties(not_a_plugin PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${EQBENCH_TEST_PLUGIN_DIR}/not_a_plugin)

eqbench_add_test(sdk_tests SOURCES options_test.cpp fields_test.cpp objective_test.cpp adapter_test.cpp LIBS eqbench_sdk)

eqbench_add_test(plugin_host_tests SOURCES plugin_host_test.cpp list_command_test.cpp
                 LIBS eqbench_plugin_host nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS})
target_compile_definitions(plugin_host_tests PRIVATE
  EQBENCH_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins"
  EQBENCH_TEST_PLUGIN_DIR="${EQBENCH_TEST_PLUGIN_DIR}")
target_include_directories(plugin_host_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/datasets)  # input_error_of.hpp
add_dependencies(plugin_host_tests eqbench eqbench_plugins wrong_abi_plugin bad_schema_plugin faulty_plugin not_a_plugin)

# Out of tree: install the SDK component to a prefix, build docs/examples/minimal_plugin against it
# with find_package(eqbench), then load it with eqbench list and run the conformance suite on it.
add_test(NAME sdk_out_of_tree_plugin
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DEXAMPLE_DIR=${PROJECT_SOURCE_DIR}/docs/examples/minimal_plugin
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/out_of_tree
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 -DEQBENCH=$<TARGET_FILE:eqbench>
                 -DCONFORMANCE=$<TARGET_FILE:plugin_conformance_tests>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/out_of_tree_test.cmake)
set_tests_properties(sdk_out_of_tree_plugin PROPERTIES TIMEOUT 300)
