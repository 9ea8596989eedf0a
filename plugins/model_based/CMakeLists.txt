# The channel estimation of the model-based plugin, a static library of its own so that
# tests/plugins/model_based can test it directly. Linked into model-based through eqbench_add_plugin's LIBS.
add_library(eqbench_pulse_response STATIC pulse_response.cpp)
target_include_directories(eqbench_pulse_response PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(eqbench_pulse_response PUBLIC Eigen3::Eigen)
set_target_properties(eqbench_pulse_response PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
