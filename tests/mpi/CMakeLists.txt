# The data-parallel tests (include/mapg/distributed/): one small Catch2 binary run under mpiexec, as the ctest
# entries mpi.ranks_1 and mpi.ranks_2 (label "mpi"). Only the loopback interface and shared memory are used,
# so they need no network; two ranks oversubscribe a machine of fewer cores.

add_executable(mapg_mpi_tests test_data_parallel.cpp)
target_link_libraries(mapg_mpi_tests PRIVATE mapg::mpi mapg_test_main mapg_project_options)
target_include_directories(mapg_mpi_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)  # examples/distributed/

# Open MPI's mpiexec: shared memory between the ranks (btl vader, called sm from Open MPI 5 on, which keeps
# vader as an alias) and its own runtime wired over loopback only; no binding, so two ranks share any core.
execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE mapg_mpiexec_version ERROR_QUIET)
if(mapg_mpiexec_version MATCHES "Open MPI|OpenRTE")
  set(MAPG_MPIEXEC_FLAGS --oversubscribe --bind-to none --mca btl self,vader --mca oob_tcp_if_include lo)
else()
  set(MAPG_MPIEXEC_FLAGS)
endif()
foreach(ranks 1 2)
  add_test(NAME mpi.ranks_${ranks}
    COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} ${MAPG_MPIEXEC_FLAGS} ${MPIEXEC_PREFLAGS}
      $<TARGET_FILE:mapg_mpi_tests> ${MPIEXEC_POSTFLAGS} -w NoTests)
  # CI runs as root, which Open MPI refuses unless both variables say so; they change nothing for other users.
  set_tests_properties(mpi.ranks_${ranks} PROPERTIES LABELS "mpi" TIMEOUT 120 PROCESSORS ${ranks}
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endforeach()

# The programs under mpiexec: train data-parallel over ranks (train_ranks.sh), and mapg-experiment's grid over
# ranks, checked against the local runner, started again, and with a rank killed (experiment_ranks.sh).
if(MAPG_BUILD_EXAMPLES)
  set(mapg_mpiexec ${MPIEXEC_EXECUTABLE} ${MAPG_MPIEXEC_FLAGS})
  add_test(NAME mpi.train_ranks
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/train_ranks.sh $<TARGET_FILE:train> ${CMAKE_CURRENT_BINARY_DIR}/train_ranks
      ${mapg_mpiexec})
  add_test(NAME mpi.experiment_ranks
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/experiment_ranks.sh $<TARGET_FILE:mapg-experiment> $<TARGET_FILE:train>
      ${PROJECT_SOURCE_DIR}/tests/examples/tiny-experiment.json ${CMAKE_CURRENT_BINARY_DIR}/experiment_ranks
      ${mapg_mpiexec})
  set_tests_properties(mpi.train_ranks mpi.experiment_ranks PROPERTIES LABELS "mpi" TIMEOUT 300 PROCESSORS 2
    ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")
endif()
