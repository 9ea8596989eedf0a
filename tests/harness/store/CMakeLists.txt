# The crash test SIGKILLs this writer in the middle of a trial (store_test.cpp, StoreCrashTest).
add_executable(store_crash_writer store_crash_writer.cpp)
target_link_libraries(store_crash_writer PRIVATE eqbench_store)

eqbench_add_test(store_tests SOURCES store_test.cpp LIBS eqbench_store)
target_compile_definitions(store_tests PRIVATE STORE_CRASH_WRITER="$<TARGET_FILE:store_crash_writer>")
target_include_directories(store_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/datasets)  # input_error_of.hpp
add_dependencies(store_tests store_crash_writer)

# Crafts a version-1 store with SQLite directly (the migration test).
eqbench_add_test(store_deployment_tests SOURCES store_deployment_test.cpp LIBS eqbench_store SQLite::SQLite3)
target_include_directories(store_deployment_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests/datasets)

# Schema version 3 and the migration of version-1 and -2 files (made with SQLite directly).
eqbench_add_test(store_schema_tests SOURCES store_schema_test.cpp LIBS eqbench_store SQLite::SQLite3)
