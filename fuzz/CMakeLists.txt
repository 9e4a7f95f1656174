# mapg's libFuzzer targets: a project of its own, built with clang's -fsanitize=fuzzer,address,undefined apart from
# the main build. tests/fuzz/CMakeLists.txt builds it as an ExternalProject and runs each target on its corpus for a
# bounded time (ctest -L fuzz); README.md here says how to run a target longer. One translation unit per target,
# at -O1 -g, so that the build stays cheap.
cmake_minimum_required(VERSION 3.20)
project(mapg_fuzz LANGUAGES CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "mapg fuzz targets: libFuzzer needs clang (configure with -DCMAKE_CXX_COMPILER=clang++)")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)
find_package(CLI11 2.1 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)

get_filename_component(MAPG_SOURCE_DIR ${CMAKE_CURRENT_SOURCE_DIR}/.. ABSOLUTE)
# Every undefined-behaviour report stops the run, so that libFuzzer keeps the input that caused it.
set(MAPG_FUZZ_FLAGS -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)

# The targets (<name>.cpp each): experiment files, a run's config.json, SCR datagrams both ways, .trk tracks and
# checkpoints.
set(MAPG_FUZZ_TARGETS experiment_file config_json scr_datagram track_file checkpoint_file)
foreach(name IN LISTS MAPG_FUZZ_TARGETS)
  add_executable(${name}_fuzzer ${name}.cpp)
  target_compile_options(${name}_fuzzer PRIVATE ${MAPG_FUZZ_FLAGS} -O1 -g)
  target_link_options(${name}_fuzzer PRIVATE ${MAPG_FUZZ_FLAGS})
  target_include_directories(${name}_fuzzer PRIVATE ${MAPG_SOURCE_DIR}/include ${MAPG_SOURCE_DIR}/examples)
  target_link_libraries(${name}_fuzzer PRIVATE Eigen3::Eigen Threads::Threads)
endforeach()
target_link_libraries(experiment_file_fuzzer PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(config_json_fuzzer PRIVATE nlohmann_json::nlohmann_json CLI11::CLI11)
target_compile_definitions(config_json_fuzzer PRIVATE MAPG_VERSION="fuzz")
