# A project that vendors mapg's source tree and adds it with add_subdirectory; it links mapg::mapg only.
# MAPG_SOURCE_DIR (where the vendored copy is) is set by run_consumer.cmake.
cmake_minimum_required(VERSION 3.20)
project(mapg_consumer_add_subdirectory LANGUAGES CXX)

if(NOT MAPG_SOURCE_DIR)
  message(FATAL_ERROR "set MAPG_SOURCE_DIR to mapg's source tree")
endif()
add_subdirectory(${MAPG_SOURCE_DIR} mapg)

# As a subproject mapg must add none of its own tests, examples or benchmarks, and no install rules.
get_property(mapg_subdirs DIRECTORY ${MAPG_SOURCE_DIR} PROPERTY SUBDIRECTORIES)
get_property(mapg_tests DIRECTORY ${MAPG_SOURCE_DIR} PROPERTY TESTS)
if(mapg_subdirs OR mapg_tests OR MAPG_BUILD_TESTS OR MAPG_BUILD_EXAMPLES OR MAPG_BUILD_BENCH OR MAPG_INSTALL)
  message(FATAL_ERROR "mapg as a subproject added its own parts: subdirectories '${mapg_subdirs}', "
    "tests '${mapg_tests}', MAPG_BUILD_TESTS=${MAPG_BUILD_TESTS} MAPG_BUILD_EXAMPLES=${MAPG_BUILD_EXAMPLES} "
    "MAPG_BUILD_BENCH=${MAPG_BUILD_BENCH} MAPG_INSTALL=${MAPG_INSTALL}")
endif()
get_directory_property(mapg_version DIRECTORY ${MAPG_SOURCE_DIR} DEFINITION mapg_VERSION)
if(DEFINED MAPG_EXPECTED_VERSION AND NOT mapg_version VERSION_EQUAL MAPG_EXPECTED_VERSION)
  message(FATAL_ERROR "mapg's project version is ${mapg_version}, expected ${MAPG_EXPECTED_VERSION}")
endif()
# The library sets the language level only; warnings and -march are the consumer's business.
get_target_property(mapg_options mapg::mapg INTERFACE_COMPILE_OPTIONS)
if(mapg_options)
  message(FATAL_ERROR "mapg::mapg imposes compile options on its users: ${mapg_options}")
endif()

add_executable(consumer ${CMAKE_CURRENT_SOURCE_DIR}/../consumer.cpp)
target_compile_definitions(consumer PRIVATE MAPG_CONSUMER="add_subdirectory")
target_link_libraries(consumer PRIVATE mapg::mapg)
