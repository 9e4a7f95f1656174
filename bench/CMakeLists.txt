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

# TD3 trained end to end: on the pendulum at 64-64, and with MuJoCo the td3_modern case on HalfCheetah at 256-256
# (bench/README.md).
add_executable(td3_bench td3_bench.cpp)
target_link_libraries(td3_bench PRIVATE mapg::mapg mapg_project_options)
include(${PROJECT_SOURCE_DIR}/examples/mujoco/find_mujoco.cmake)
if(mujoco_FOUND)
  target_link_libraries(td3_bench PRIVATE mujoco::mujoco)
  target_include_directories(td3_bench PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  target_compile_definitions(td3_bench PRIVATE MAPG_WITH_MUJOCO
    MAPG_MUJOCO_MODEL_DIR="${PROJECT_SOURCE_DIR}/examples/mujoco/models")
endif()

# A3C training throughput with 1, 2 and 4 worker threads on the pendulum (docs/a3c.md).
add_executable(a3c_bench a3c_bench.cpp)
target_link_libraries(a3c_bench PRIVATE mapg::mapg mapg_project_options)

# env_bench: MuJoCo task env steps/s against a raw mj_step loop, and the parallel runner's scaling.
if(mujoco_FOUND)
  add_executable(env_bench env_bench.cpp)
  target_link_libraries(env_bench PRIVATE mapg::mapg mujoco::mujoco mapg_project_options)
  target_include_directories(env_bench PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  target_compile_definitions(env_bench PRIVATE MAPG_MUJOCO_MODEL_DIR="${PROJECT_SOURCE_DIR}/examples/mujoco/models")
else()
  message(STATUS "mapg: MuJoCo not found (install libmujoco-dev); skipping env_bench")
endif()

# allreduce_bench: the gradient averages that data-parallel training over MPI adds to an update (docs/distributed.md).
if(TARGET mapg::mpi)
  add_executable(allreduce_bench allreduce_bench.cpp)
  target_link_libraries(allreduce_bench PRIVATE mapg::mpi mapg_project_options)
endif()
