# The MuJoCo adapter, task, runner and smoke-training tests: one Catch2 binary, mapg_mujoco_tests.
# tests/CMakeLists.txt adds this directory only when MuJoCo is found.
include(${PROJECT_SOURCE_DIR}/examples/mujoco/find_mujoco.cmake)

file(GLOB MAPG_MUJOCO_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(mapg_mujoco_tests ${CMAKE_CURRENT_SOURCE_DIR}/../main.cpp ${MAPG_MUJOCO_TEST_SOURCES})
# test_mujoco_settings.cpp walks the settings through the programs' flags and config.json (header-only libraries).
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
target_link_libraries(mapg_mujoco_tests PRIVATE mapg::mapg mujoco::mujoco Catch2::Catch2 mapg_project_options
  CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(mapg_mujoco_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_compile_definitions(mapg_mujoco_tests PRIVATE
  MAPG_MUJOCO_MODEL_DIR="${PROJECT_SOURCE_DIR}/examples/mujoco/models")
catch_discover_tests(mapg_mujoco_tests EXTRA_ARGS -w NoTests PROPERTIES LABELS "mujoco")
