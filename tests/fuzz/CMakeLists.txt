# The libFuzzer targets of fuzz/ (experiment files, config.json, SCR datagrams both ways, .trk tracks, checkpoints):
# built with clang as a project of their own, an ExternalProject, so that the main build keeps its compiler and
# flags; and run by ctest (label fuzz), each for MAPG_FUZZ_SECONDS from its committed corpus, which stays as it is
# (new inputs go to this build tree). Left out, with a message, where no clang++ links -fsanitize=fuzzer.
option(MAPG_FUZZ "Build the libFuzzer targets of fuzz/ and run each under ctest, when clang can" ON)
set(MAPG_FUZZ_SECONDS 10 CACHE STRING "How long ctest runs each fuzz target, in seconds")
if(NOT MAPG_FUZZ)
  message(STATUS "mapg: MAPG_FUZZ is OFF; the fuzz targets are left out")
  return()
endif()

find_program(MAPG_FUZZ_CXX NAMES clang++ clang++-14 DOC "clang++ for the libFuzzer targets of fuzz/")
if(MAPG_FUZZ_CXX AND NOT MAPG_FUZZ_CXX_WORKS)
  # libFuzzer and the sanitizers' runtimes are packaged apart from clang (Debian: libclang-rt-14-dev): link one.
  set(probe ${CMAKE_CURRENT_BINARY_DIR}/probe)
  file(WRITE ${probe}/probe.cpp "#include <cstddef>\n#include <cstdint>\n"
    "extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${MAPG_FUZZ_CXX} -fsanitize=fuzzer,address,undefined ${probe}/probe.cpp -o ${probe}/probe
    RESULT_VARIABLE probe_result OUTPUT_QUIET ERROR_QUIET)
  if(probe_result EQUAL 0)
    set(MAPG_FUZZ_CXX_WORKS ON CACHE INTERNAL "clang++ links -fsanitize=fuzzer,address,undefined")
  endif()
endif()
if(NOT MAPG_FUZZ_CXX_WORKS)
  message(STATUS "mapg: no clang++ that links -fsanitize=fuzzer (Debian: clang, libclang-rt-14-dev); skipping the "
    "fuzz targets")
  return()
endif()
message(STATUS "mapg: fuzz targets with ${MAPG_FUZZ_CXX}, ${MAPG_FUZZ_SECONDS} s each under ctest")

include(ExternalProject)
set(fuzz_args -DCMAKE_CXX_COMPILER=${MAPG_FUZZ_CXX} -DCMAKE_BUILD_TYPE=)
if(CMAKE_CXX_COMPILER_LAUNCHER)
  list(APPEND fuzz_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER})
endif()
if(CMAKE_PREFIX_PATH)
  list(APPEND fuzz_args "-DCMAKE_PREFIX_PATH=${CMAKE_PREFIX_PATH}")
endif()
set(fuzz_build ${CMAKE_CURRENT_BINARY_DIR}/build)
ExternalProject_Add(mapg_fuzz
  SOURCE_DIR ${PROJECT_SOURCE_DIR}/fuzz
  BINARY_DIR ${fuzz_build}
  CMAKE_ARGS ${fuzz_args}
  INSTALL_COMMAND ""
  # The inner build knows which headers each target includes; this project does not: ask it every time.
  BUILD_ALWAYS ON)

foreach(name experiment_file config_json scr_datagram track_file checkpoint_file)
  add_test(NAME fuzz.${name}
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh ${fuzz_build}/${name}_fuzzer
      ${PROJECT_SOURCE_DIR}/fuzz/corpus/${name} ${CMAKE_CURRENT_BINARY_DIR}/runs/${name} ${MAPG_FUZZ_SECONDS})
  math(EXPR timeout "${MAPG_FUZZ_SECONDS} + 120")
  set_tests_properties(fuzz.${name} PROPERTIES LABELS "fuzz" TIMEOUT ${timeout})
endforeach()
