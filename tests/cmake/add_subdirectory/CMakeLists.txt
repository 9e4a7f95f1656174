# A project that vendors mapg's source tree and adds it with add_subdirectory; it links mapg::mapg only.
# MAPG_SOURCE_DIR (where the vendored copy is) is set by run_consumer.cmake.
cmake_minimum_required(VERSION 3.20)
project(mapg_consumer_add_subdirectory LANGUAGES CXX)

if(NOT MAPG_SOURCE_DIR)
  message(FATAL_ERROR "set MAPG_SOURCE_DIR to mapg's source tree")
endif()
add_subdirectory(${MAPG_SOURCE_DIR} mapg)

include(${CMAKE_CURRENT_SOURCE_DIR}/../consumer_checks.cmake)
mapg_check_subproject(${MAPG_SOURCE_DIR})
mapg_add_consumer(add_subdirectory)
