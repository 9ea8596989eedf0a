# Child processes: exit status, the timeout's kill of the whole group, the log's last line.
eqbench_add_test(process_tests SOURCES worker_process_test.cpp LIBS eqbench_process)
