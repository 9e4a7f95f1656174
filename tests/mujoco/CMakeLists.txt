# The MuJoCo adapter, task and runner tests (mapg_mujoco_tests) and the smoke-training tests (mapg_mujoco_smoke_tests).
# tests/CMakeLists.txt adds this directory only when MuJoCo is found.
include(${PROJECT_SOURCE_DIR}/examples/mujoco/find_mujoco.cmake)

file(GLOB MAPG_MUJOCO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
# The smoke-training tests train every task: a binary of their own at -O1, as tests/CMakeLists.txt does for
# mapg_training_tests.
list(REMOVE_ITEM MAPG_MUJOCO_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_mujoco_smoke.cpp)
add_executable(mapg_mujoco_tests ${MAPG_MUJOCO_TEST_SOURCES})
add_executable(mapg_mujoco_smoke_tests test_mujoco_smoke.cpp)
mapg_compile_optimized(test_mujoco_smoke.cpp)
# test_mujoco_settings.cpp walks the settings through the programs' flags and config.json (header-only libraries).
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
foreach(binary mapg_mujoco_tests mapg_mujoco_smoke_tests)
  target_link_libraries(${binary} PRIVATE mapg::mapg mujoco::mujoco mapg_test_main mapg_project_options
    mapg_test_sanitizers CLI11::CLI11 nlohmann_json::nlohmann_json)
  target_include_directories(${binary} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  target_compile_definitions(${binary} PRIVATE MAPG_MUJOCO_MODEL_DIR="${PROJECT_SOURCE_DIR}/examples/mujoco/models")
  catch_discover_tests(${binary} EXTRA_ARGS -w NoTests PROPERTIES LABELS "mujoco")
endforeach()

# rollout's command line: help with the task's settings as flags, bad input refused with status 2 naming the flag and
# the value; and docs/mujoco.md's settings tables against the descriptions.
if(MAPG_BUILD_EXAMPLES)
  include(${PROJECT_SOURCE_DIR}/tests/cmake/command_line_tests.cmake)
  mapg_command_line_test(example.rollout_help rollout "--help" 0 "--env\\.terminate_when_unhealthy.*--env\\.max_episode_steps")
  mapg_command_line_test(example.rollout_task_help rollout "--env=humanoid --help" 0 "Env settings \\(humanoid\\)")
  mapg_command_line_test(example.rollout_bad_value rollout "--env.ctrl_cost_weight -1" 2 "--env\\.ctrl_cost_weight.*-1")
  mapg_command_line_test(example.rollout_bad_interval rollout "--env humanoid --env.healthy_z_low=3" 2
    "HumanoidConfig\\.healthy_z_low.*3")
  mapg_command_line_test(example.rollout_bad_count rollout "--episodes 0" 2 "--episodes: must be >= 1 \\(got 0\\)")
  mapg_command_line_test(example.rollout_unknown_task rollout "--env nope" 2 "--env: nope")
  mapg_command_line_test(example.rollout_settings rollout
    "--env walker2d --env.terminate_when_unhealthy=false --env.max_episode_steps 5 --out ${CMAKE_CURRENT_BINARY_DIR}/rollout-settings.csv"
    0 "walker2d, random policy: 1 episode")
  foreach(task hopper walker2d halfcheetah swimmer humanoid)
    mapg_settings_table_test(example.rollout_settings_table_${task} rollout "--env ${task} --list-settings"
      docs/mujoco.md)
  endforeach()
endif()
