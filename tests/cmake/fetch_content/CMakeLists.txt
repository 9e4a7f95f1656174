# A project that gets mapg with FetchContent from a local source tree (no download) and links mapg::mapg only.
# MAPG_SOURCE_DIR (the local tree) is set by run_consumer.cmake.
cmake_minimum_required(VERSION 3.20)
project(mapg_consumer_fetch_content LANGUAGES CXX)

if(NOT MAPG_SOURCE_DIR)
  message(FATAL_ERROR "set MAPG_SOURCE_DIR to mapg's source tree")
endif()
include(FetchContent)
FetchContent_Declare(mapg SOURCE_DIR ${MAPG_SOURCE_DIR})
FetchContent_MakeAvailable(mapg)

# As a subproject mapg must add none of its own tests, examples or benchmarks, and no install rules.
get_property(mapg_subdirs DIRECTORY ${mapg_SOURCE_DIR} PROPERTY SUBDIRECTORIES)
get_property(mapg_tests DIRECTORY ${mapg_SOURCE_DIR} PROPERTY TESTS)
if(mapg_subdirs OR mapg_tests OR MAPG_BUILD_TESTS OR MAPG_BUILD_EXAMPLES OR MAPG_BUILD_BENCH OR MAPG_INSTALL)
  message(FATAL_ERROR "mapg as a subproject added its own parts: subdirectories '${mapg_subdirs}', "
    "tests '${mapg_tests}', MAPG_BUILD_TESTS=${MAPG_BUILD_TESTS} MAPG_BUILD_EXAMPLES=${MAPG_BUILD_EXAMPLES} "
    "MAPG_BUILD_BENCH=${MAPG_BUILD_BENCH} MAPG_INSTALL=${MAPG_INSTALL}")
endif()
get_directory_property(mapg_version DIRECTORY ${mapg_SOURCE_DIR} DEFINITION mapg_VERSION)
if(DEFINED MAPG_EXPECTED_VERSION AND NOT mapg_version VERSION_EQUAL MAPG_EXPECTED_VERSION)
  message(FATAL_ERROR "mapg's project version is ${mapg_version}, expected ${MAPG_EXPECTED_VERSION}")
endif()
# The library sets the language level only; warnings and -march are the consumer's business.
get_target_property(mapg_options mapg::mapg INTERFACE_COMPILE_OPTIONS)
if(mapg_options)
  message(FATAL_ERROR "mapg::mapg imposes compile options on its users: ${mapg_options}")
endif()

add_executable(consumer ${CMAKE_CURRENT_SOURCE_DIR}/../consumer.cpp)
target_compile_definitions(consumer PRIVATE MAPG_CONSUMER="fetch_content")
target_link_libraries(consumer PRIVATE mapg::mapg)
