# A project that uses an installed mapg: find_package(mapg CONFIG) and mapg::mapg, nothing else.
# MAPG_EXPECTED_PREFIX and MAPG_EXPECTED_VERSION are set by run_consumer.cmake to check what was found.
cmake_minimum_required(VERSION 3.20)
project(mapg_consumer_find_package LANGUAGES CXX)

find_package(mapg CONFIG REQUIRED)
# Without COMPONENTS mpi the package must not look for MPI, nor define mapg::mpi (tests/cmake/find_package_mpi/).
if(TARGET mapg::mpi OR TARGET MPI::MPI_CXX)
  message(FATAL_ERROR "find_package(mapg) without COMPONENTS mpi brought in mapg::mpi or MPI")
endif()

if(DEFINED MAPG_EXPECTED_VERSION AND NOT mapg_VERSION VERSION_EQUAL MAPG_EXPECTED_VERSION)
  message(FATAL_ERROR "found mapg ${mapg_VERSION}, expected ${MAPG_EXPECTED_VERSION}")
endif()
if(DEFINED MAPG_EXPECTED_PREFIX)
  cmake_path(IS_PREFIX MAPG_EXPECTED_PREFIX "${mapg_DIR}" NORMALIZE from_prefix)
  if(NOT from_prefix)
    message(FATAL_ERROR "mapg was found in ${mapg_DIR}, not in the fresh install under ${MAPG_EXPECTED_PREFIX}")
  endif()
  get_target_property(mapg_includes mapg::mapg INTERFACE_INCLUDE_DIRECTORIES)
  if(NOT mapg_includes)
    message(FATAL_ERROR "the installed mapg::mapg has no include directory")
  endif()
  foreach(dir IN LISTS mapg_includes)
    cmake_path(IS_PREFIX MAPG_EXPECTED_PREFIX "${dir}" NORMALIZE from_prefix)
    if(NOT from_prefix)
      message(FATAL_ERROR "the installed mapg::mapg uses headers from ${dir}, outside ${MAPG_EXPECTED_PREFIX}")
    endif()
  endforeach()
endif()

include(${CMAKE_CURRENT_SOURCE_DIR}/../consumer_checks.cmake)
mapg_add_consumer(find_package)
