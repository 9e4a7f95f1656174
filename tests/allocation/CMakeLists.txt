# The allocation tests: one binary of its own, because it interposes the C allocator (allocation_counter.cpp)
# and so must stay out of any build whose sanitizer runtime interposes it too. Each test case is a ctest entry.
add_executable(mapg_allocation_tests ../main.cpp allocation_counter.cpp test_allocation.cpp test_allocation_wide.cpp)
target_link_libraries(mapg_allocation_tests PRIVATE mapg::mapg Catch2::Catch2 mapg_project_options)
catch_discover_tests(mapg_allocation_tests EXTRA_ARGS -w NoTests)
