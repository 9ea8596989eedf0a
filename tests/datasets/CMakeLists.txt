eqbench_add_test(datasets_tests
  SOURCES
    atomic_file_test.cpp
    waveform_io_test.cpp
    touchstone_test.cpp
    generator_test.cpp
    dataset_test.cpp
    channel_response_test.cpp
    import_test.cpp
  LIBS eqbench_datasets eqbench_eye)

# The default preset's calibration (generates all eight default units: about 30 s).
eqbench_add_test(calibration_tests SOURCES calibration_test.cpp LIBS eqbench_datasets eqbench_equalizers)
