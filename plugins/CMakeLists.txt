# The optimizer plugins, one folder per family, each built by eqbench_add_plugin into build/plugins/
# (<name>.so). `eqbench_plugins` builds them all. One line per plugin:
add_custom_target(eqbench_plugins)
eqbench_add_plugin(NAME grid SOURCES grid/grid.cpp)
eqbench_add_plugin(NAME random SOURCES random/random.cpp)
add_subdirectory(common)  # eqbench_search_common: what pso, ga, nlopt and pagmo share
eqbench_add_plugin(NAME pso SOURCES pso/pso.cpp LIBS eqbench_search_common)
eqbench_add_plugin(NAME ga SOURCES ga/ga.cpp LIBS eqbench_search_common)
eqbench_add_plugin(NAME nlopt SOURCES nlopt/nlopt.cpp LIBS eqbench_search_common NLopt::nlopt)
eqbench_add_plugin(NAME pagmo SOURCES pagmo/pagmo.cpp LIBS eqbench_search_common Pagmo::pagmo)
add_subdirectory(bayesopt)  # eqbench_gaussian_process: the GP and expected improvement of bayesopt
eqbench_add_plugin(NAME bayesopt SOURCES bayesopt/bayesopt.cpp LIBS eqbench_gaussian_process eqbench_search_common NLopt::nlopt)
add_subdirectory(model_based)  # eqbench_pulse_response: the channel estimate of model-based
eqbench_add_plugin(NAME model-based SOURCES model_based/model_based.cpp LIBS eqbench_pulse_response Ceres::ceres)
add_subdirectory(rl_common)  # eqbench_rl_common: what the learning plugins share (LibTorch blocks, state, epoch loop)
add_subdirectory(dr_ib_a2c)  # eqbench_actor_critic: the algorithm of dr-ib-a2c, a2c and bayesian-a2c
eqbench_add_plugin(NAME dr-ib-a2c SOURCES dr_ib_a2c/dr_ib_a2c.cpp LIBS eqbench_actor_critic)
eqbench_add_plugin(NAME a2c SOURCES a2c/a2c.cpp LIBS eqbench_actor_critic)
eqbench_add_plugin(NAME bayesian-a2c SOURCES bayesian_a2c/bayesian_a2c.cpp LIBS eqbench_actor_critic)
eqbench_add_plugin(NAME qlearning SOURCES qlearning/qlearning.cpp LIBS eqbench_rl_common)
eqbench_add_plugin(NAME ddpg SOURCES ddpg/ddpg.cpp LIBS eqbench_rl_common)
