cmake_minimum_required(VERSION 3.20)
project(mapg VERSION 0.1.0 DESCRIPTION "Multiple Action Policy Gradients: header-only C++20 RL for continuous control"
        LANGUAGES CXX)

string(COMPARE EQUAL "${CMAKE_SOURCE_DIR}" "${PROJECT_SOURCE_DIR}" MAPG_TOP_LEVEL)
option(MAPG_BUILD_TESTS "Build mapg's unit tests" ${MAPG_TOP_LEVEL})
option(MAPG_BUILD_EXAMPLES "Build mapg's example programs" ${MAPG_TOP_LEVEL})
option(MAPG_BUILD_BENCH "Build mapg's benchmarks" ${MAPG_TOP_LEVEL})
option(MAPG_NATIVE "Compile mapg's own programs with -march=native (never applied to consumers)" ON)
option(MAPG_INSTALL "Generate mapg's install and export rules" ${MAPG_TOP_LEVEL})
# The allocation tests (tests/allocation/) interpose malloc, as a sanitizer's runtime does: a build with
# -fsanitize=address, memory or thread in its flags leaves them out unless told otherwise.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[a-z,]*(address|memory|thread)")
  set(MAPG_SANITIZED ON)
else()
  set(MAPG_SANITIZED OFF)
endif()
if(MAPG_SANITIZED)
  option(MAPG_ALLOCATION_TESTS "Build the allocation tests (they interpose malloc: off under a sanitizer)" OFF)
else()
  option(MAPG_ALLOCATION_TESTS "Build the allocation tests (they interpose malloc: off under a sanitizer)" ON)
endif()
if(MAPG_ALLOCATION_TESTS AND MAPG_SANITIZED)
  message(WARNING "mapg: MAPG_ALLOCATION_TESTS is ON in a sanitizer build; their malloc interposition will clash "
                  "with the sanitizer's runtime")
endif()

if(MAPG_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Threads REQUIRED)  # A3C's worker threads
# Before the target: its INSTALL_INTERFACE include directory is CMAKE_INSTALL_INCLUDEDIR.
include(GNUInstallDirs)

# The library: headers only. It carries the language level and Eigen, and no optimisation or warning flags.
add_library(mapg INTERFACE)
add_library(mapg::mapg ALIAS mapg)
target_compile_features(mapg INTERFACE cxx_std_20)
target_link_libraries(mapg INTERFACE Eigen3::Eigen Threads::Threads)
target_include_directories(mapg INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)

# mapg::mpi, the optional data-parallel part (include/mapg/distributed/): mapg plus MPI's C API, for code that
# includes those headers. Without MPI (or with -DCMAKE_DISABLE_FIND_PACKAGE_MPI=ON) it and its tests are left out.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  add_library(mapg_mpi INTERFACE)
  add_library(mapg::mpi ALIAS mapg_mpi)
  set_target_properties(mapg_mpi PROPERTIES EXPORT_NAME mpi)
  target_link_libraries(mapg_mpi INTERFACE mapg MPI::MPI_CXX)
  set(MAPG_HAS_MPI ON)
else()
  message(STATUS "mapg: MPI not found (install libopenmpi-dev and openmpi-bin); mapg::mpi and its tests are left out")
  set(MAPG_HAS_MPI OFF)
endif()

# Flags for mapg's own targets (tests, examples, benchmarks) only.
add_library(mapg_project_options INTERFACE)
target_compile_options(mapg_project_options INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion>
  # GCC 12 reports maybe-uninitialized inside its own AVX-512 intrinsics when inlining Eigen kernels.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-maybe-uninitialized>)
if(MAPG_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag(-march=native MAPG_HAS_MARCH_NATIVE)
  if(MAPG_HAS_MARCH_NATIVE)
    target_compile_options(mapg_project_options INTERFACE -march=native)
  endif()
endif()

if(MAPG_INSTALL)
  include(CMakePackageConfigHelpers)
  install(DIRECTORY include/mapg DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
  install(TARGETS mapg EXPORT mapgTargets)
  install(EXPORT mapgTargets NAMESPACE mapg:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/mapg)
  # mapg::mpi in an export set of its own, which mapgConfig.cmake loads only for find_package(mapg COMPONENTS mpi).
  if(MAPG_HAS_MPI)
    install(TARGETS mapg_mpi EXPORT mapgMpiTargets)
    install(EXPORT mapgMpiTargets NAMESPACE mapg:: DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/mapg)
  endif()
  configure_package_config_file(cmake/mapgConfig.cmake.in ${PROJECT_BINARY_DIR}/mapgConfig.cmake
    INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/mapg)
  # Header-only: any architecture may use the package.
  write_basic_package_version_file(${PROJECT_BINARY_DIR}/mapgConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${PROJECT_BINARY_DIR}/mapgConfig.cmake ${PROJECT_BINARY_DIR}/mapgConfigVersion.cmake
    DESTINATION ${CMAKE_INSTALL_DATADIR}/cmake/mapg)
  install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/mapg)
endif()

if(MAPG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MAPG_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(MAPG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
