# Tests of the TORCS-style simulator and its SCR protocol (examples/torcs): one Catch2 binary. The SCR
# tests talk over loopback (127.0.0.1, ports picked by the system) with bounded loops and time-outs.
add_executable(mapg_torcs_tests ${PROJECT_SOURCE_DIR}/tests/main.cpp
  test_track.cpp test_car.cpp test_env.cpp test_scr.cpp test_picture.cpp)
target_include_directories(mapg_torcs_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_compile_definitions(mapg_torcs_tests PRIVATE MAPG_TORCS_TRACK_DIR="${PROJECT_SOURCE_DIR}/examples/torcs/tracks")
target_link_libraries(mapg_torcs_tests PRIVATE mapg::mapg Catch2::Catch2 mapg_project_options)
catch_discover_tests(mapg_torcs_tests EXTRA_ARGS -w NoTests)

# The drive program end to end: the scripted driver on the oval, with its CSV and pictures.
if(MAPG_BUILD_EXAMPLES)
  add_test(NAME example.torcs_drive
    COMMAND drive --track oval --episode-steps 300 --out ${CMAKE_CURRENT_BINARY_DIR}/drive-smoke)
  set_tests_properties(example.torcs_drive PROPERTIES
    LABELS "examples" PASS_REGULAR_EXPRESSION "scripted driver: [0-9.]+ m raced in 300 steps")
endif()
