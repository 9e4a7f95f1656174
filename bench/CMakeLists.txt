# mapg's benchmarks (bench/README.md): update throughput of the agent against this machine's GEMM peak.
# torch_reference.py, the PyTorch reference of the same update, runs on its own with Debian's python3-torch.
add_executable(update_bench update_bench.cpp)
target_link_libraries(update_bench PRIVATE mapg::mapg mapg_project_options)
# GCC 12 with -march=native on AVX-512 machines reports `_mm512_undefined_ps()` inside Eigen's packet
# transposes as maybe-uninitialized (a false positive in the compiler's own intrinsics header, reached by
# inlining, so marking Eigen as a system include does not silence it).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_compile_options(update_bench PRIVATE -Wno-maybe-uninitialized)
endif()

# TD3 trained end to end on the pendulum (bench/README.md).
add_executable(td3_bench td3_bench.cpp)
target_link_libraries(td3_bench PRIVATE mapg::mapg mapg_project_options)

# A3C training throughput with 1, 2 and 4 worker threads on the pendulum (docs/a3c.md).
add_executable(a3c_bench a3c_bench.cpp)
target_link_libraries(a3c_bench PRIVATE mapg::mapg mapg_project_options)
