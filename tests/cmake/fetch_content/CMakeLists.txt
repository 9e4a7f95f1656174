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

include(${CMAKE_CURRENT_SOURCE_DIR}/../consumer_checks.cmake)
mapg_check_subproject(${mapg_SOURCE_DIR})
mapg_add_consumer(fetch_content)
