# The Information-Bottleneck latent proxy (docs/latent.md), in three parts so that LibTorch is in
# two translation units and loaded only by the processes that use it:
#   eqbench_latent_core   the model file, the latent geometry (anchor, distances), rewards, training windows
#   eqbench_latent        LatentModel and McDropout: calls into the LibTorch library, loaded on first use
#   eqbench_latent_torch  libeqbench_latent_torch.so: training and inference (network.cpp, training.cpp)
add_library(eqbench_latent_core STATIC
  src/encoder_config.cpp
  src/input_features.cpp
  src/geometry.cpp
  src/reward.cpp
  src/model_file.cpp
  src/training_data.cpp
)
target_include_directories(eqbench_latent_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_latent_core PUBLIC eqbench_datasets eqbench_eye eqbench_equalizers nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt)
add_library(eqbench::latent_core ALIAS eqbench_latent_core)

set(EQBENCH_LATENT_BACKEND_DIR ${CMAKE_BINARY_DIR}/lib)
add_library(eqbench_latent_torch SHARED src/network.cpp src/training.cpp)
target_link_libraries(eqbench_latent_torch PRIVATE eqbench_latent_core torch fmt::fmt)
# Only eqbench_latent_backend is exported (also no template instantiation of the static libraries
# inside), so nothing here can interpose on a symbol of the process that loads it.
set(latent_backend_map "${CMAKE_CURRENT_BINARY_DIR}/eqbench_latent_torch.map")
file(CONFIGURE OUTPUT "${latent_backend_map}" CONTENT "{ global: eqbench_latent_backend; local: *; };\n")
target_link_options(eqbench_latent_torch PRIVATE LINKER:--no-undefined "LINKER:--version-script=${latent_backend_map}")
set_target_properties(eqbench_latent_torch PROPERTIES CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
                      LIBRARY_OUTPUT_DIRECTORY ${EQBENCH_LATENT_BACKEND_DIR})

add_library(eqbench_latent STATIC src/latent_model.cpp)
target_link_libraries(eqbench_latent PUBLIC eqbench_latent_core PRIVATE ${CMAKE_DL_LIBS} fmt::fmt)
target_compile_definitions(eqbench_latent PRIVATE EQBENCH_LATENT_BACKEND_DIR="${EQBENCH_LATENT_BACKEND_DIR}")
add_dependencies(eqbench_latent eqbench_latent_torch)  # whatever links the proxy can load it
add_library(eqbench::latent ALIAS eqbench_latent)
