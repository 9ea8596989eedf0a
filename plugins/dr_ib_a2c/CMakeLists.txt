# eqbench_actor_critic: the algorithm of dr-ib-a2c (actor_critic.cpp, the one LibTorch translation
# unit), which the a2c and bayesian-a2c plugins configure as their special cases.
add_library(eqbench_actor_critic STATIC actor_critic.cpp)
target_include_directories(eqbench_actor_critic PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(eqbench_actor_critic PUBLIC eqbench_rl_common)
set_target_properties(eqbench_actor_critic PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
