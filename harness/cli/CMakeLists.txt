# The eqbench command line (build/bin/eqbench).
add_executable(eqbench
  main.cpp
  bench_command.cpp
  data_commands.cpp
  eye_commands.cpp
  si_plot_commands.cpp
  list_command.cpp
  progress.cpp
  report_command.cpp
  export_command.cpp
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
                      eqbench_report eqbench_report_plots eqbench_si_plots
                      CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt)

# The worker that runs one trial for `eqbench run` (harness/runner/worker.hpp). Its own program:
# its SHA-256 is the eqbench build identity stored with every trial (docs/store.md), so it links
# only what a trial runs.
add_executable(eqbench-worker worker_main.cpp)
target_link_libraries(eqbench-worker PRIVATE eqbench_runner fmt::fmt)
add_dependencies(eqbench eqbench-worker)  # eqbench run starts it from its own folder
