# scripts/scaling.sh at a tiny size: its CSV, JSON, gnuplot data and figures against the run
# stores it leaves, and its one-line argument errors. About 10 s.
add_test(NAME scaling_script_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scaling_test.sh $<TARGET_FILE:eqbench> ${PROJECT_SOURCE_DIR})
set_tests_properties(scaling_script_test PROPERTIES TIMEOUT 300 LABELS "integration")
