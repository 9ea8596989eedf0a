add_subdirectory(eye)
add_subdirectory(equalizers)
add_subdirectory(latent)
