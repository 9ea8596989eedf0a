# cmake -P: the conformance suite must fail when it finds no plugin or its filter selects none
# (gtest alone passes with 0 tests). CONFORMANCE is the suite's binary, WORK_DIR a scratch folder.
function(expect_failure what pattern)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(status EQUAL 0)
    message(FATAL_ERROR "${what}: the suite passed:\n${out}\n${err}")
  endif()
  if(NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "${what}: expected '${pattern}' in:\n${out}\n${err}")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}/bin" "${WORK_DIR}/empty")
# Away from build/bin, the folder beside the executable (../plugins) does not exist.
file(COPY "${CONFORMANCE}" DESTINATION "${WORK_DIR}/bin")
get_filename_component(name "${CONFORMANCE}" NAME)
set(copy "${WORK_DIR}/bin/${name}")
expect_failure("an empty plugin folder" "FindsPlugins"
               ${CMAKE_COMMAND} -E env EQBENCH_PLUGIN_PATH=${WORK_DIR}/empty ${copy})
expect_failure("an empty plugin folder, plugin tests only" "no test ran: the plugins found \\(none\\)"
               ${CMAKE_COMMAND} -E env EQBENCH_PLUGIN_PATH=${WORK_DIR}/empty ${copy} --gtest_filter=Plugins/*)
expect_failure("a filter naming no plugin" "no test ran"
               ${CMAKE_COMMAND} -E env EQBENCH_PLUGIN_PATH= ${CONFORMANCE} --gtest_filter=*/no_such_plugin)
message(STATUS "the conformance suite fails without plugins and with a filter that selects none")
