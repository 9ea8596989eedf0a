# What the learning plugins' tests share (no LibTorch): a synthetic problem with a known best action,
# its training set, and fitting a plugin from the build tree.
add_library(eqbench_learning_test_support STATIC learning_test_support.cpp)
target_link_libraries(eqbench_learning_test_support PUBLIC eqbench_plugin_host GTest::gtest)
target_compile_definitions(eqbench_learning_test_support PRIVATE EQBENCH_PLUGIN_DIR="${CMAKE_BINARY_DIR}/plugins")

# The blocks themselves (the one LibTorch test translation unit).
eqbench_add_test(rl_common_tests SOURCES rl_common_test.cpp LIBS eqbench_rl_common eqbench_learning_test_support)
