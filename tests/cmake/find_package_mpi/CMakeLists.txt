# A project that uses an installed mapg's optional component: find_package(mapg CONFIG COMPONENTS mpi) and
# mapg::mpi, which brings MPI. Run (as one process, no mpiexec) by run_consumer.cmake when mapg has MPI.
cmake_minimum_required(VERSION 3.20)
project(mapg_consumer_find_package_mpi LANGUAGES CXX)

find_package(mapg CONFIG REQUIRED COMPONENTS mpi)
if(NOT TARGET mapg::mpi OR NOT TARGET MPI::MPI_CXX)
  message(FATAL_ERROR "find_package(mapg COMPONENTS mpi) gave no mapg::mpi or no MPI::MPI_CXX")
endif()
if(DEFINED MAPG_EXPECTED_VERSION AND NOT mapg_VERSION VERSION_EQUAL MAPG_EXPECTED_VERSION)
  message(FATAL_ERROR "found mapg ${mapg_VERSION}, expected ${MAPG_EXPECTED_VERSION}")
endif()

add_executable(consumer consumer_mpi.cpp)
target_link_libraries(consumer PRIVATE mapg::mpi)
