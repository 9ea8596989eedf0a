# The Gaussian process and expected improvement of the bayesopt plugin, a static library of its own
# so that tests/plugins/bayesopt can test them directly. Linked into bayesopt through eqbench_add_plugin's LIBS.
add_library(eqbench_gaussian_process STATIC src/gaussian_process.cpp)
target_include_directories(eqbench_gaussian_process PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_gaussian_process PUBLIC Eigen3::Eigen PRIVATE Ceres::ceres)
set_target_properties(eqbench_gaussian_process PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
