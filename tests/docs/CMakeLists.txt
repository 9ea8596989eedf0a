# The plugins' option tables in docs/*.md against `eqbench list --json` (keys, defaults, ranges,
# origins). Run after building the plugins (`eqbench_plugins`, and `python` when built).
add_test(NAME plugin_option_tables_test
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/plugin_option_tables_test.py $<TARGET_FILE:eqbench>
                 ${PROJECT_SOURCE_DIR}/docs)
