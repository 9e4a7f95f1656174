# The allocation tests: one binary of its own, because it interposes the C allocator (allocation_counter.cpp)
# and so must stay out of any build whose sanitizer runtime interposes it too (MAPG_ALLOCATION_TESTS, off under a
# sanitizer). Each test case is a ctest entry.
add_executable(mapg_allocation_tests allocation_counter.cpp test_allocation.cpp test_allocation_wide.cpp)
target_link_libraries(mapg_allocation_tests PRIVATE mapg::mapg mapg_test_main mapg_project_options)
# The MuJoCo tasks' env steps, when MuJoCo is found.
include(${PROJECT_SOURCE_DIR}/examples/mujoco/find_mujoco.cmake)
if(mujoco_FOUND)
  target_sources(mapg_allocation_tests PRIVATE test_allocation_mujoco.cpp)
  target_link_libraries(mapg_allocation_tests PRIVATE mujoco::mujoco)
  target_include_directories(mapg_allocation_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  target_compile_definitions(mapg_allocation_tests PRIVATE
    MAPG_MUJOCO_MODEL_DIR="${PROJECT_SOURCE_DIR}/examples/mujoco/models")
endif()
catch_discover_tests(mapg_allocation_tests EXTRA_ARGS -w NoTests)
