eqbench_add_test(experiments_tests SOURCES experiments_test.cpp ablation_tables_test.cpp
                 LIBS eqbench_experiments eqbench_plugin_host eqbench_datasets nlohmann_json::nlohmann_json fmt::fmt)
# The shipped experiments are checked against the built plugins' schemas.
add_dependencies(experiments_tests eqbench_plugins)
# [evaluators.latent]: model files with placeholder weights (no LibTorch).
eqbench_add_test(latent_experiment_tests SOURCES latent_experiment_test.cpp
                 LIBS eqbench_experiments eqbench_latent_core eqbench_datasets fmt::fmt)
# The registry of [report] column kinds against the docs' lists of them (no plugins needed).
eqbench_add_test(report_column_kinds_tests SOURCES report_column_kinds_test.cpp LIBS eqbench_experiments)
