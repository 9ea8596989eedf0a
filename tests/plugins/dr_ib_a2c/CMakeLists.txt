eqbench_add_test(dr_ib_a2c_plugin_tests SOURCES dr_ib_a2c_test.cpp LIBS eqbench_learning_test_support)
add_dependencies(dr_ib_a2c_plugin_tests dr-ib-a2c_plugin)
# On generated units with the true eye (the runner's eye objective): no LibTorch here either.
eqbench_add_test(dr_ib_a2c_stability_tests SOURCES dr_ib_a2c_stability_test.cpp LIBS eqbench_learning_test_support eqbench_runner)
add_dependencies(dr_ib_a2c_stability_tests dr-ib-a2c_plugin)
