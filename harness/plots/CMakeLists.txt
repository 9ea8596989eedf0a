# PNG pictures (cairo): the folded eye density plot, and the eye's openings it marks.
add_library(eqbench_plots STATIC src/eye_plot.cpp src/eye_margins.cpp)
target_include_directories(eqbench_plots PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_plots PUBLIC eqbench_eye PRIVATE Cairo::cairo fmt::fmt)

# The report's figures (gnuplot scripts and data from a run's store, drawn as PNG and SVG) and the
# latent proxy's figures drawn the same way.
add_library(eqbench_report_plots STATIC
  src/report_plots.cpp
  src/report_data.cpp
  src/eye_figure.cpp
  src/distribution_figure.cpp
  src/convergence_figure.cpp
  src/anytime_figures.cpp
  src/params_figure.cpp
  src/deployment_figures.cpp
  src/return_distribution_figure.cpp
  src/latent_plots.cpp
)
target_include_directories(eqbench_report_plots PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_report_plots
  PUBLIC eqbench_store eqbench_report
  PRIVATE eqbench_plots eqbench_process eqbench_experiments eqbench_equalizers eqbench_stats
          eqbench_datasets Eigen3::Eigen fmt::fmt)
add_library(eqbench::report_plots ALIAS eqbench_report_plots)

# The signal-integrity figures (si_plots.hpp): a unit's channel and an eye's bathtubs, drawn by
# gnuplot through the report figures' writer.
add_library(eqbench_si_plots STATIC src/channel_figure.cpp src/bathtub_figure.cpp)
target_include_directories(eqbench_si_plots PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_si_plots PUBLIC eqbench_eye eqbench_datasets eqbench_report_plots PRIVATE eqbench_plots eqbench_experiments fmt::fmt)
