eqbench_add_test(stats_tests SOURCES stats_vectors_test.cpp stats_test.cpp bootstrap_test.cpp
                 LIBS eqbench_stats eqbench_sdk nlohmann_json::nlohmann_json)
