# The report tables: renderers on a hand-built model, BuildReport on hand-written stores, and
# eqbench report end to end on a tiny real run (the random and grid plugins).
eqbench_add_test(report_tests SOURCES report_render_test.cpp report_build_test.cpp report_cli_test.cpp report_columns_test.cpp
                 rank_stability_test.cpp anytime_test.cpp export_cli_test.cpp
                 LIBS eqbench_report eqbench_store eqbench_experiments eqbench_stats eqbench_datasets eqbench_eye
                      nlohmann_json::nlohmann_json fmt::fmt)
# The unit bootstrap's internals are tested directly.
target_include_directories(report_tests PRIVATE ${PROJECT_SOURCE_DIR}/harness/report/src)
add_dependencies(report_tests eqbench random_plugin grid_plugin)

# Table IX and the deployment classes on hand-made numbers and a hand-written store.
eqbench_add_test(deployment_report_tests SOURCES deployment_report_test.cpp
                 LIBS eqbench_report eqbench_store eqbench_experiments eqbench_stats nlohmann_json::nlohmann_json)
