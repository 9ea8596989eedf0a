# The report figures from a tiny stored run: PNG and SVG from gnuplot, the data files' numbers,
# determinism, and a missing, failing or hanging gnuplot.
eqbench_add_test(report_plots_tests SOURCES report_plots_test.cpp
                 LIBS eqbench_report_plots eqbench_runner eqbench_store eqbench_stats eqbench_datasets eqbench_eye fmt::fmt)
# The latent proxy's figures: the PCA projection and the data of every figure (no LibTorch).
eqbench_add_test(latent_plots_tests SOURCES latent_plots_test.cpp LIBS eqbench_report_plots eqbench_datasets)
# The deployment and risk-return figures' data, from hand-made tables (no gnuplot needed).
eqbench_add_test(deployment_plots_tests SOURCES deployment_plots_test.cpp
                 LIBS eqbench_report_plots eqbench_report eqbench_stats fmt::fmt)
target_include_directories(deployment_plots_tests PRIVATE ${PROJECT_SOURCE_DIR}/harness/plots/src)
# The signal-integrity figures: the bathtub's numbers on analytic eyes, the channel figure's loss
# against the loss computed elsewhere, and the files written with and without gnuplot.
eqbench_add_test(si_plots_tests SOURCES si_plots_test.cpp LIBS eqbench_si_plots eqbench_plots eqbench_datasets)
