# The A3C tests again, built with ThreadSanitizer: its workers share the agent's global parameters, and this
# run shows that they do so without a data race. One small binary (tests/test_a3c.cpp only, with the shared
# Catch2 main, which starts no thread: instrumented code compiles slowly), registered as the ctest entry
# `tsan.a3c` (label "tsan").
# The learning check ([slow]) is left out: instrumented, it would take minutes and prove nothing more.
# Skipped when the compiler cannot build and link with -fsanitize=thread (its runtime, libtsan, ships with
# GCC and Clang on Linux).

include(CheckCXXSourceCompiles)
set(CMAKE_REQUIRED_FLAGS -fsanitize=thread)
set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=thread)
check_cxx_source_compiles("#include <thread>
int main() { std::thread t([] {}); t.join(); }" MAPG_HAS_TSAN)
unset(CMAKE_REQUIRED_FLAGS)
unset(CMAKE_REQUIRED_LINK_OPTIONS)

if(NOT MAPG_HAS_TSAN)
  message(STATUS "mapg: the compiler cannot build with -fsanitize=thread; skipping the tsan.a3c test")
  return()
endif()

add_executable(mapg_tsan_tests ../test_a3c.cpp)
# Not mapg_project_options: the main test binary already holds test_a3c.cpp to the warning flags, and
# without -march=native GCC 12 does not report its AVX-512 intrinsics as uninitialised at -O1.
target_link_libraries(mapg_tsan_tests PRIVATE mapg::mapg mapg_test_main)
# -O1 keeps the instrumented run fast and its reports readable; -g gives the reports file and line.
target_compile_options(mapg_tsan_tests PRIVATE -fsanitize=thread -g -O1)
target_link_options(mapg_tsan_tests PRIVATE -fsanitize=thread)

# TSan of GCC 12 expects the address-space layout of vm.mmap_rnd_bits <= 28 and dies at start-up
# ("unexpected memory mapping") on kernels that randomise more. `setarch -R` runs the test without address
# randomisation, so it works on either; used when it works here (it needs the personality syscall).
set(MAPG_TSAN_LAUNCHER)
find_program(MAPG_SETARCH setarch)
if(MAPG_SETARCH)
  execute_process(COMMAND ${MAPG_SETARCH} ${CMAKE_HOST_SYSTEM_PROCESSOR} -R true RESULT_VARIABLE setarch_result
    OUTPUT_QUIET ERROR_QUIET)
  if(setarch_result EQUAL 0)
    set(MAPG_TSAN_LAUNCHER ${MAPG_SETARCH} ${CMAKE_HOST_SYSTEM_PROCESSOR} -R)
  endif()
endif()

# halt_on_error: the first race fails the test (TSan's exit code 66), instead of a passing run with a report.
add_test(NAME tsan.a3c COMMAND ${MAPG_TSAN_LAUNCHER} $<TARGET_FILE:mapg_tsan_tests> "~[slow]" -w NoTests)
set_tests_properties(tsan.a3c PROPERTIES
  LABELS "tsan"
  ENVIRONMENT "TSAN_OPTIONS=halt_on_error=1:exitcode=66:second_deadlock_stack=1"
  TIMEOUT 300)
