# The true eye diagram: window area, mask test, eye height/width and centre.
# eye.cpp holds the definition's steps; time_base.cpp the exact time base, window_fold.cpp the fold
# plan, simd_kernels.cpp the SIMD back ends (their headers stay in src/: nothing outside uses them).
add_library(eqbench_eye STATIC src/eye.cpp src/time_base.cpp src/window_fold.cpp src/simd_kernels.cpp src/eye_labeler.cpp)
target_include_directories(eqbench_eye PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_eye PUBLIC eqbench_datasets)
add_library(eqbench::eye ALIAS eqbench_eye)
# The interpolation a + f (b - a) must round the same in every SIMD version of the fold (and in the
# reference of the tests): no fused multiply-add.
set_source_files_properties(src/eye.cpp src/window_fold.cpp src/simd_kernels.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
