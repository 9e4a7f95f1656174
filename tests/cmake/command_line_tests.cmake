# ctest entries for the example programs' command lines (include() it where the programs are known).

# `program args` (one string) exits with `status` and prints what the regular expression `output` matches.
function(mapg_command_line_test name program args status output)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}> "-DARGS=${args}"
    -DSTATUS=${status} "-DOUTPUT=${output}" -P ${PROJECT_SOURCE_DIR}/tests/cmake/check_command_line.cmake)
  set_tests_properties(${name} PROPERTIES LABELS "examples")
endfunction()

# Every settings row `program args` prints (its --list-settings) stands in `doc` (relative to the source tree).
function(mapg_settings_table_test name program args doc)
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:${program}> "-DARGS=${args}"
    -DDOC=${PROJECT_SOURCE_DIR}/${doc} -P ${PROJECT_SOURCE_DIR}/tests/cmake/check_settings_table.cmake)
  set_tests_properties(${name} PROPERTIES LABELS "examples;docs")
endfunction()
