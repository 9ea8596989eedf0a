# The latent proxy: geometry, model file and training windows without LibTorch; the network on
# tiny synthetic windows.
eqbench_add_test(latent_geometry_tests SOURCES geometry_test.cpp model_file_test.cpp training_data_test.cpp input_features_test.cpp
                 LIBS eqbench_latent_core)
eqbench_add_test(latent_model_tests SOURCES latent_model_test.cpp envelope_model_test.cpp LIBS eqbench_latent)
