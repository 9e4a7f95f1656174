# Tests of the TORCS-style simulator and its SCR protocol (examples/torcs): one Catch2 binary. The SCR
# tests talk over loopback (127.0.0.1, ports picked by the system) with bounded loops and time-outs.
add_executable(mapg_torcs_tests
  test_track.cpp test_car.cpp test_env.cpp test_scr.cpp test_picture.cpp test_film.cpp test_settings.cpp)
target_include_directories(mapg_torcs_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)
target_compile_definitions(mapg_torcs_tests PRIVATE MAPG_TORCS_TRACK_DIR="${PROJECT_SOURCE_DIR}/examples/torcs/tracks")
# test_settings.cpp walks the settings through the programs' flags and config.json (header-only libraries).
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 CONFIG REQUIRED)
target_link_libraries(mapg_torcs_tests PRIVATE mapg::mapg mapg_test_main mapg_project_options mapg_test_sanitizers
  CLI11::CLI11 nlohmann_json::nlohmann_json)
catch_discover_tests(mapg_torcs_tests EXTRA_ARGS -w NoTests)

# The drive program end to end: the scripted driver on the oval, with its CSV and pictures.
if(MAPG_BUILD_EXAMPLES)
  add_test(NAME example.torcs_drive
    COMMAND drive --track oval --episode-steps 300 --out ${CMAKE_CURRENT_BINARY_DIR}/drive-smoke)
  set_tests_properties(example.torcs_drive PROPERTIES
    LABELS "examples" PASS_REGULAR_EXPRESSION "scripted driver: [0-9.]+ m raced in 300 steps")

  # drive --video/--frames and train --video-every on the racing simulator (needs ffmpeg: scripts/install-deps.sh).
  add_test(NAME example.drive_video
    COMMAND bash ${PROJECT_SOURCE_DIR}/tests/examples/drive_video.sh $<TARGET_FILE:drive> $<TARGET_FILE:train>
      ${CMAKE_CURRENT_BINARY_DIR}/drive_video)
  set_tests_properties(example.drive_video PROPERTIES LABELS "examples")

  # The command lines of drive and torcs_server: help, flags made from the settings, bad input refused with
  # status 2 naming the flag and the value; and the docs' settings tables against the descriptions.
  include(${PROJECT_SOURCE_DIR}/tests/cmake/command_line_tests.cmake)
  mapg_command_line_test(example.drive_help drive "--help" 0 "--env\\.random_start.*--env\\.car\\.mass")
  mapg_command_line_test(example.drive_bad_value drive "--env.car.mass=-5" 2 "--env\\.car\\.mass.*-5")
  mapg_command_line_test(example.drive_bad_alias drive "--episode-steps 0" 2 "--env\\.max_episode_steps.*0")
  mapg_command_line_test(example.drive_bad_text drive "--env.random_start maybe" 2 "random_start.*maybe")
  mapg_command_line_test(example.drive_unknown_flag drive "--no-such-flag 3" 2 "no-such-flag")
  mapg_command_line_test(example.drive_relation drive "--env.car.rpm_tickover 9500" 2 "env\\.car\\.rpm_tickover")
  mapg_command_line_test(example.drive_bad_track drive "--track nowhere" 2 "no shipped track named 'nowhere'")
  mapg_command_line_test(example.drive_warmup drive "--driver ddpg --steps 10 --warmup 1000" 2
    "--warmup: must be < --steps \\(10\\)")
  mapg_command_line_test(example.drive_no_update drive "--driver mapg --steps 50 --warmup 0" 2
    "--steps: no update would ever run")
  mapg_command_line_test(example.torcs_server_help torcs_server "--help" 0 "--server\\.tick.*--server\\.car\\.mass")
  mapg_command_line_test(example.torcs_server_bad_value torcs_server "--tick=5" 2 "--server\\.tick.*5")
  # A port beyond 16 bits and negative limits (which would mean "no limit") are refused; the server listens on
  # loopback unless --address says otherwise, and its startup line says so.
  mapg_command_line_test(example.torcs_server_port_range torcs_server "-p 70000" 2
    "--server\\.port: must be an integer in \\[0, 65535\\] \\(got 70000\\)")
  mapg_command_line_test(example.torcs_server_negative_laps torcs_server "--laps -1" 2 "--server\\.laps: must be >= 0 \\(got -1\\)")
  mapg_command_line_test(example.torcs_server_negative_races torcs_server "--races -2" 2
    "--server\\.races: must be >= 0 \\(got -2\\)")
  mapg_command_line_test(example.torcs_server_negative_ticks torcs_server "--max-ticks -5" 2
    "--server\\.max_ticks: must be >= 0 \\(got -5\\)")
  mapg_command_line_test(example.torcs_server_loopback torcs_server "--server.idle_timeout 0.2 -p 0" 0
    "on 127\\.0\\.0\\.1:[0-9]+ \\(loopback only. --address 0\\.0\\.0\\.0 for every interface\\)")
  mapg_settings_table_test(example.drive_settings_table drive "--list-settings" docs/torcs.md)
  mapg_settings_table_test(example.torcs_server_settings_table torcs_server "--list-settings" docs/torcs.md)
endif()
