# scripts/scaling.sh at a tiny size: its CSV, JSON, gnuplot data and figures against the run
# stores it leaves, and its one-line argument errors. About 10 s.
add_test(NAME scaling_script_test
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scaling_test.sh $<TARGET_FILE:eqbench> ${PROJECT_SOURCE_DIR})
set_tests_properties(scaling_script_test PROPERTIES TIMEOUT 300 LABELS "integration")

# scripts/docs_numbers.py on a made-up report: the blocks it writes, what check catches, what it refuses.
add_test(NAME docs_numbers_script_test
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/docs_numbers_test.py ${PROJECT_SOURCE_DIR})
# README.md's command list against eqbench's own --help (every command listed, every listed flag real).
add_test(NAME readme_commands_test
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_commands_test.py $<TARGET_FILE:eqbench> ${PROJECT_SOURCE_DIR}/README.md)
# README.md's quick Table I against a fresh run of the quick profile (the numbers, not the times).
add_test(NAME readme_table1_quick
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/readme_table1_test.sh $<TARGET_FILE:eqbench> ${PROJECT_SOURCE_DIR})
set_tests_properties(readme_table1_quick PROPERTIES TIMEOUT 1800 LABELS "integration")
