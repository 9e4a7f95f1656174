# A sanitizer build leaves the allocation tests out (cmake -P): configures this source tree in BINARY_DIR with
# -fsanitize=address in CMAKE_CXX_FLAGS (tests only: no examples, no benchmarks) and fails unless
# MAPG_ALLOCATION_TESTS came out OFF and tests/allocation/ was not configured.
file(REMOVE_RECURSE ${BINARY_DIR})
execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${BINARY_DIR} -G ${GENERATOR} -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DMAPG_BUILD_EXAMPLES=OFF -DMAPG_BUILD_BENCH=OFF -DMAPG_INSTALL=OFF "-DCMAKE_CXX_FLAGS=-fsanitize=address"
  RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "configuring with -fsanitize=address failed (${status}):\n${out}\n${err}")
endif()
file(STRINGS ${BINARY_DIR}/CMakeCache.txt option REGEX "^MAPG_ALLOCATION_TESTS:")
if(NOT option STREQUAL "MAPG_ALLOCATION_TESTS:BOOL=OFF")
  message(FATAL_ERROR "with -fsanitize=address the cache holds '${option}', not MAPG_ALLOCATION_TESTS:BOOL=OFF")
endif()
if(EXISTS ${BINARY_DIR}/tests/allocation)
  message(FATAL_ERROR "with -fsanitize=address tests/allocation/ was configured all the same")
endif()
if(NOT out MATCHES "the allocation tests are left out")
  message(FATAL_ERROR "configuring with -fsanitize=address does not say the allocation tests are left out:\n${out}")
endif()
file(REMOVE_RECURSE ${BINARY_DIR})
message(STATUS "a sanitizer build leaves the allocation tests out")
