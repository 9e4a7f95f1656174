# ctest driver for one compile-fail test (cmake -P). Builds CONTROL_TARGET, which must compile, then TARGET,
# which must fail with output matching every `// MAPG_EXPECT_ERROR: <regex>` line of SOURCE.
# Inputs: BUILD_DIR, CONFIG (may be empty), TARGET, CONTROL_TARGET, SOURCE.

foreach(var IN ITEMS BUILD_DIR TARGET CONTROL_TARGET SOURCE)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_compile_fail.cmake: ${var} is not set")
  endif()
endforeach()

file(STRINGS ${SOURCE} expect_lines REGEX "^// MAPG_EXPECT_ERROR: ")
if(NOT expect_lines)
  message(FATAL_ERROR "${SOURCE}: a compile-fail test needs at least one '// MAPG_EXPECT_ERROR: <regex>' line")
endif()

set(config_args)
if(NOT "${CONFIG}" STREQUAL "")
  set(config_args --config ${CONFIG})
endif()

function(build target out_result out_output)
  execute_process(
    COMMAND ${CMAKE_COMMAND} --build ${BUILD_DIR} --target ${target} ${config_args}
    RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_VARIABLE output)
  set(${out_result} ${result} PARENT_SCOPE)
  set(${out_output} "${output}" PARENT_SCOPE)
endfunction()

build(${CONTROL_TARGET} result output)
if(NOT result EQUAL 0)
  message(FATAL_ERROR
    "The control build (${CONTROL_TARGET}) must compile, or the expected failure would prove nothing:\n${output}")
endif()

build(${TARGET} result output)
if(result EQUAL 0)
  message(FATAL_ERROR "${TARGET} compiled, but it must be rejected at compile time:\n${output}")
endif()

set(missing)
foreach(line IN LISTS expect_lines)
  string(REGEX REPLACE "^// MAPG_EXPECT_ERROR: " "" regex "${line}")
  if(NOT output MATCHES "${regex}")
    list(APPEND missing "${regex}")
  endif()
endforeach()
if(missing)
  list(JOIN missing "\n  " missing)
  message(FATAL_ERROR
    "${TARGET} failed to compile, but the diagnostic does not match:\n  ${missing}\nCompiler output:\n${output}")
endif()
message(STATUS "${TARGET} is rejected as expected; the compiler said:\n${output}")
