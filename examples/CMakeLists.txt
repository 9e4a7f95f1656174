# mapg's example programs. Each links only mapg::mapg (and its own adapter's dependency, if any).

# The train program draws its learning curve with this interpreter (it needs matplotlib). Debian's
# python3-matplotlib lives with /usr/bin/python3, which need not be the python3 first on PATH.
set(MAPG_PYTHON "/usr/bin/python3" CACHE FILEPATH "Python interpreter with matplotlib, used by the train example")

# What the programs share (examples/common/): their command lines on CLI11 and their records on nlohmann-json, both
# header-only Debian packages, used by the programs only (the library's headers need neither).
find_package(CLI11 2.1 CONFIG REQUIRED)
find_package(nlohmann_json 3.10 CONFIG REQUIRED)
add_library(mapg_programs INTERFACE)
target_link_libraries(mapg_programs INTERFACE mapg::mapg mapg_project_options CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(mapg_programs INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
# Drawn frames are written as PNG through zlib (common/frame_sink.hpp; Debian: zlib1g-dev).
find_package(ZLIB REQUIRED)
target_compile_definitions(mapg_programs INTERFACE MAPG_VERSION="${PROJECT_VERSION}")

# The git commit of the sources, for config.json: regenerated at every build (written only when it changed, so that
# an unchanged commit recompiles nothing); empty outside a git checkout. Only train/source_commit.cpp includes it,
# so that a new commit or an edited work tree recompiles that small file and not train's instantiations.
add_custom_target(mapg_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.hpp
    -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/generated/git_commit.hpp
  COMMENT "mapg: recording the git commit for config.json" VERBATIM)
add_library(mapg_source_commit STATIC train/source_commit.cpp)
target_include_directories(mapg_source_commit PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_dependencies(mapg_source_commit mapg_git_commit)

# One translation unit per env family, so that the program's instantiations compile in parallel.
add_executable(train train.cpp train/train_pendulum.cpp)
target_link_libraries(train PRIVATE mapg_programs mapg_source_commit ZLIB::ZLIB)
# Under mpirun, train trains one agent data-parallel over the ranks (docs/distributed.md); built without MPI, it
# refuses a launch of several ranks.
if(MAPG_HAS_MPI)
  target_sources(train PRIVATE train/ranks_mpi.cpp)
  target_link_libraries(train PRIVATE mapg::mpi)
else()
  target_sources(train PRIVATE train/ranks_alone.cpp)
endif()
target_compile_definitions(train PRIVATE
  MAPG_PLOT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/plot_learning_curve.py"
  MAPG_PYTHON="${MAPG_PYTHON}")

# On CI (the CI variable is set), the tests' build waits for train: train's instantiation units are the build's
# longest (one to two minutes each), and started first they run beside the tests' many shorter ones instead of
# ending a cold build alone on one core. It changes the order only; a developer's build of one test target does
# not wait for train.
if(DEFINED ENV{CI} AND TARGET mapg_test_main)
  add_dependencies(mapg_test_main train)
endif()

# The README's usage example, kept identical to the README by the readme.example test.
add_executable(quickstart quickstart.cpp)
target_link_libraries(quickstart PRIVATE mapg::mapg mapg_project_options)

# The MuJoCo tasks (examples/mujoco/: adapter, Hopper, Walker2d, HalfCheetah, Swimmer, Humanoid) need
# MuJoCo (Debian: libmujoco-dev). Without it the programs above still build, with the pendulum only.
include(${CMAKE_CURRENT_SOURCE_DIR}/mujoco/find_mujoco.cmake)
if(mujoco_FOUND)
  message(STATUS "mapg: MuJoCo ${mujoco_VERSION} found; building the MuJoCo tasks into train, and rollout")
  target_link_libraries(train PRIVATE mujoco::mujoco)
  target_sources(train PRIVATE train/train_mujoco_legged.cpp train/train_mujoco_other.cpp)
  target_compile_definitions(train PRIVATE MAPG_WITH_MUJOCO
    MAPG_MUJOCO_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/mujoco/models")

  add_executable(rollout mujoco/rollout.cpp)
  # --frames: MuJoCo's renderer on Mesa's EGL (examples/mujoco/offscreen_renderer.hpp), PNGs through zlib.
  find_package(OpenGL REQUIRED COMPONENTS EGL)
  target_link_libraries(rollout PRIVATE mapg_programs mujoco::mujoco OpenGL::EGL ZLIB::ZLIB)
  target_link_libraries(train PRIVATE OpenGL::EGL)  # train --video-every, train --rollout-video
  target_compile_definitions(rollout PRIVATE MAPG_MUJOCO_MODEL_DIR="${CMAKE_CURRENT_SOURCE_DIR}/mujoco/models")
  add_dependencies(rollout train)  # rollout --run DIR hands the run to train
else()
  message(STATUS "mapg: MuJoCo not found (install libmujoco-dev); skipping the MuJoCo tasks and rollout")
endif()

# The TORCS-style racing simulator, its SCR server and the drive program (docs/torcs.md).
add_subdirectory(torcs)

# train --env torcs[:track] uses the simulator's headers and shipped tracks.
target_link_libraries(train PRIVATE mapg_torcs)
target_compile_definitions(train PRIVATE MAPG_WITH_TORCS)
target_sources(train PRIVATE train/train_torcs.cpp)

# The experiment runner: runs an experiment file's grid with train and writes the report (docs/experiments.md).
add_executable(mapg-experiment experiment.cpp)
target_link_libraries(mapg-experiment PRIVATE mapg_programs)
target_compile_definitions(mapg-experiment PRIVATE
  MAPG_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/experiment_report.py"
  MAPG_PYTHON="${MAPG_PYTHON}")
add_dependencies(mapg-experiment train)
# Under mpirun, rank 0 hands the grid's runs to the other ranks (experiment/mpi_pool.hpp, docs/distributed.md).
if(MAPG_HAS_MPI)
  target_link_libraries(mapg-experiment PRIVATE mapg::mpi)
  target_compile_definitions(mapg-experiment PRIVATE MAPG_WITH_MPI)
endif()
