# eqbench_rl_common: what the learning plugins (dr-ib-a2c, a2c, bayesian-a2c, qlearning, ddpg)
# share. training.cpp needs no LibTorch (state, standardization, calibration, validation, the epoch
# loop, the common options); blocks.cpp holds the LibTorch blocks (networks, critics, losses, replay)
# and learning_method.cpp the frame of Fit and Optimize every learning plugin fills in (each
# translation unit that includes torch costs ~15 s and ~1 GB to compile).
add_library(eqbench_rl_common STATIC src/training.cpp src/blocks.cpp src/learning_method.cpp)
target_include_directories(eqbench_rl_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_rl_common PUBLIC eqbench::sdk torch)
set_target_properties(eqbench_rl_common PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
