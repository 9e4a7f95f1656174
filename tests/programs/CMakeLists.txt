# The programs' shared parts (examples/common/, examples/train/): settings on the command line and in config.json for
# every env and agent of the registries. Their own binary: it needs the programs' header-only libraries and the envs.
add_executable(mapg_program_tests test_train_settings.cpp test_registry_entries.cpp
  test_presets.cpp)
target_link_libraries(mapg_program_tests PRIVATE mapg_programs mapg_source_commit mapg_test_main mapg_test_sanitizers)
target_include_directories(mapg_program_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)
include(${PROJECT_SOURCE_DIR}/examples/mujoco/find_mujoco.cmake)
if(mujoco_FOUND)
  target_link_libraries(mapg_program_tests PRIVATE mujoco::mujoco)
  target_compile_definitions(mapg_program_tests PRIVATE MAPG_WITH_MUJOCO
    MAPG_MUJOCO_MODEL_DIR="${PROJECT_SOURCE_DIR}/examples/mujoco/models")
endif()
target_link_libraries(mapg_program_tests PRIVATE mapg_torcs)
target_compile_definitions(mapg_program_tests PRIVATE MAPG_WITH_TORCS)
catch_discover_tests(mapg_program_tests EXTRA_ARGS -w NoTests PROPERTIES LABELS "programs")
