# The Information-Bottleneck latent proxy (docs/latent.md). Two libraries, so that only what needs
# the network links LibTorch, and only two translation units include it:
#   eqbench_latent_core  the model file, the latent geometry (anchor, distances), training windows
#   eqbench_latent       training and inference (network.cpp, training.cpp: LibTorch, CPU)
add_library(eqbench_latent_core STATIC
  src/encoder_config.cpp
  src/geometry.cpp
  src/model_file.cpp
  src/training_data.cpp
)
target_include_directories(eqbench_latent_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_latent_core PUBLIC eqbench_datasets eqbench_eye eqbench_equalizers nlohmann_json::nlohmann_json
                      PRIVATE fmt::fmt)
add_library(eqbench::latent_core ALIAS eqbench_latent_core)

add_library(eqbench_latent STATIC src/network.cpp src/training.cpp)
target_link_libraries(eqbench_latent PUBLIC eqbench_latent_core PRIVATE torch fmt::fmt)
add_library(eqbench::latent ALIAS eqbench_latent)
