# Waveform types, file formats, Touchstone import, the synthetic DDR5 generator, dataset folders.
add_library(eqbench_datasets STATIC
  src/atomic_file.cpp
  src/waveform_io.cpp
  src/touchstone.cpp
  src/real_fft.cpp
)
target_include_directories(eqbench_datasets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(eqbench_datasets PUBLIC fmt::fmt PRIVATE FFTW3::fftw3)
if(NOT EQBENCH_FUZZ)
  target_sources(eqbench_datasets PRIVATE
    src/generator.cpp
    src/channel_response.cpp
    src/dataset.cpp
    src/labels.cpp
    src/import.cpp
  )
  target_link_libraries(eqbench_datasets PUBLIC Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus OpenSSL::Crypto)
endif()
add_library(eqbench::datasets ALIAS eqbench_datasets)
