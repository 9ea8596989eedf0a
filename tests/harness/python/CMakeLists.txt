# The Python package and the Python-optimizer plugin (harness/python). The pytest files run with
# Debian's interpreter on build/python, one CTest test per file (they run in parallel); the
# plugin's C++ test runs `eqbench run` on scripts it writes, the shipped examples included.
set(python_test_environment
  "PYTHONPATH=${EQBENCH_PYTHON_DIR}"
  "EQBENCH_CLI=$<TARGET_FILE:eqbench>"
  "EQBENCH_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
  "EQBENCH_BUILD_DIR=${CMAKE_BINARY_DIR}"
  "EQBENCH_PLUGIN_PATH=")
foreach(suite module env install)
  add_test(NAME python_${suite}_tests
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py)
  set_tests_properties(python_${suite}_tests PROPERTIES ENVIRONMENT "${python_test_environment}" TIMEOUT 600)
endforeach()

eqbench_add_test(python_plugin_tests SOURCES python_plugin_test.cpp
                 LIBS eqbench_store eqbench_datasets eqbench_eye fmt::fmt)
add_dependencies(python_plugin_tests eqbench eqbench-worker python_plugin pso_plugin random_plugin eqbench_python)
