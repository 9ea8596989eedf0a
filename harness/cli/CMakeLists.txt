# The eqbench command line (build/bin/eqbench).
add_executable(eqbench
  main.cpp
  bench_command.cpp
  data_commands.cpp
  eye_commands.cpp
  list_command.cpp
  progress.cpp
  report_command.cpp
  run_commands.cpp
  run_progress.cpp
  stats_command.cpp
  latent_commands.cpp
  latent_units.cpp
  encoder_commands.cpp
  encoder_metrics.cpp
  encoder_sweep.cpp
)
target_include_directories(eqbench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(eqbench PRIVATE eqbench_datasets eqbench_equalizers eqbench_plots eqbench_plugin_host eqbench_runner eqbench_stats
                      eqbench_latent
                      eqbench_report eqbench_report_plots
                      CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)
