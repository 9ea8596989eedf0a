# DFE-4 and CTLE+DFE-4 with normalized parameters.
add_library(eqbench_equalizers STATIC
  src/dfe.cpp
  src/ctle.cpp
  src/equalizer.cpp
  src/grid_search.cpp
  src/physical_params.cpp
  src/window_equalizer.cpp
)
target_include_directories(eqbench_equalizers PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_equalizers PUBLIC eqbench_eye PRIVATE fmt::fmt)
add_library(eqbench::equalizers ALIAS eqbench_equalizers)
# The CTLE and the DFE are built for several instruction sets (target_clones); without fused
# multiply-adds every build rounds as the x86-64 baseline does, so results do not depend on the CPU.
set_source_files_properties(src/dfe.cpp src/ctle.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
