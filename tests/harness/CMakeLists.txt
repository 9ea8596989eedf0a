eqbench_add_test(harness_tests SOURCES eye_plot_test.cpp cli_test.cpp eye_commands_test.cpp si_commands_test.cpp data_commands_test.cpp
                 LIBS eqbench_plots eqbench_datasets nlohmann_json::nlohmann_json fmt::fmt)
add_dependencies(harness_tests eqbench random_plugin)
# eqbench stats paired against the reference vectors (the library itself: tests/harness/stats).
eqbench_add_test(stats_command_tests SOURCES stats_command_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(stats_command_tests eqbench)
# eqbench bench: its JSON keys and errors (docs/timing.md).
eqbench_add_test(bench_command_tests SOURCES bench_command_test.cpp LIBS nlohmann_json::nlohmann_json)
add_dependencies(bench_command_tests eqbench random_plugin)
# eqbench encoder table and sweep on the tiny dataset: Table III of a tiny run, the encoders a
# sweep trains, and the data of their figures.
eqbench_add_test(encoder_commands_tests SOURCES encoder_commands_test.cpp
                 LIBS eqbench_datasets eqbench_eye nlohmann_json::nlohmann_json fmt::fmt)
add_dependencies(encoder_commands_tests eqbench random_plugin)
