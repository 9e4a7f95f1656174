# The unit, MuJoCo, racing and program tests run under AddressSanitizer and UndefinedBehaviorSanitizer: linked
# with `mapg_test_sanitizers`, their binaries stop at the first out-of-bounds access, use after free, leak,
# signed or float-to-integer overflow, bad shift, division by zero, invalid bool or enum value, or reached
# `unreachable`, and the test fails. libstdc++'s and Eigen's own bounds checks are on too (_GLIBCXX_ASSERTIONS,
# -UNDEBUG): an index beyond a vector or a matrix aborts the test. Left out of these binaries: the learning checks
# (tests/test_learning.cpp, their own binary at full speed) and the allocation tests (which interpose malloc).
#
# Of UBSan's checks, those that instrument every pointer use (alignment, null, object-size, pointer-overflow)
# and vptr are off: they double the compile time of Eigen's kernels, and ASan already stops on the memory errors
# they would report. The instrumented code is built at -O0, which compiles in about 60 % of -O1's time; the few
# sources whose tests train agents for thousands of steps are built at -O1 (mapg_compile_optimized below), which
# runs them about four times as fast.
#
# MAPG_SANITIZE_TESTS (default ON where the compiler can build and link it) turns this off, e.g. for a debugger
# session or a profile; a build whose CMAKE_CXX_FLAGS already ask for a sanitizer leaves it off.

include(CheckCXXSourceCompiles)
set(MAPG_TEST_SANITIZER_FLAGS -fsanitize=address,undefined,float-cast-overflow
    -fno-sanitize=alignment,null,object-size,pointer-overflow,vptr -fno-sanitize-recover=all)
set(CMAKE_REQUIRED_FLAGS ${MAPG_TEST_SANITIZER_FLAGS})
set(CMAKE_REQUIRED_LINK_OPTIONS ${MAPG_TEST_SANITIZER_FLAGS})
check_cxx_source_compiles("#include <vector>
int main() { std::vector<int> v(3); return v[1]; }" MAPG_HAS_ASAN_UBSAN)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)

if(MAPG_HAS_ASAN_UBSAN AND NOT MAPG_SANITIZED)
  set(mapg_sanitize_default ON)
else()
  set(mapg_sanitize_default OFF)
endif()
option(MAPG_SANITIZE_TESTS "Build the unit, MuJoCo, racing and program tests with ASan and UBSan" ${mapg_sanitize_default})

add_library(mapg_test_sanitizers INTERFACE)
if(MAPG_SANITIZE_TESTS)
  if(NOT MAPG_HAS_ASAN_UBSAN)
    message(FATAL_ERROR "mapg: MAPG_SANITIZE_TESTS is ON, but ${CMAKE_CXX_COMPILER} cannot build and link with "
                        "${MAPG_TEST_SANITIZER_FLAGS} (GCC's libasan and libubsan ship with g++ on Debian)")
  endif()
  # -fno-omit-frame-pointer: whole stacks in the reports. Instrumented (seen at -O3), GCC 12 reports its own AVX-512
  # intrinsics (_mm512_undefined_ps, inlined from Eigen's kernels) as uninitialised: -Wno-uninitialized.
  target_compile_options(mapg_test_sanitizers INTERFACE ${MAPG_TEST_SANITIZER_FLAGS} -O0 -fno-omit-frame-pointer
    -UNDEBUG $<$<CXX_COMPILER_ID:GNU>:-Wno-uninitialized>)
  target_compile_definitions(mapg_test_sanitizers INTERFACE _GLIBCXX_ASSERTIONS)
  target_link_options(mapg_test_sanitizers INTERFACE ${MAPG_TEST_SANITIZER_FLAGS})
  # The runtimes' options, built into the binaries so that a test run by hand behaves as under ctest.
  target_sources(mapg_test_sanitizers INTERFACE ${CMAKE_CURRENT_LIST_DIR}/../sanitizers/sanitizer_options.cpp)
  message(STATUS "mapg: the unit, MuJoCo, racing and program tests are built with ASan and UBSan")
else()
  message(STATUS "mapg: MAPG_SANITIZE_TESTS is OFF; the tests are built without sanitizers")
endif()

# Test sources whose tests train agents for thousands of steps (seconds at -O1, four times as long at -O0):
# -O1. Called by the directories that own them.
function(mapg_compile_optimized)
  if(MAPG_SANITIZE_TESTS)
    set_source_files_properties(${ARGN} DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR} PROPERTIES COMPILE_OPTIONS -O1)
  endif()
endfunction()
