# The TORCS-style racing simulator (docs/torcs.md): headers in this directory, tracks in tracks/.
# mapg_torcs carries the include path ("torcs/...") and the shipped tracks' directory; `train --env torcs`
# links it too.
add_library(mapg_torcs INTERFACE)
target_include_directories(mapg_torcs INTERFACE ${PROJECT_SOURCE_DIR}/examples)
target_compile_definitions(mapg_torcs INTERFACE MAPG_TORCS_TRACK_DIR="${CMAKE_CURRENT_SOURCE_DIR}/tracks")
target_link_libraries(mapg_torcs INTERFACE mapg::mapg)

# drive and torcs_server read their flags with CLI11 (header-only), made from the settings' descriptions.
find_package(CLI11 CONFIG REQUIRED)

# drive --video/--frames writes its frames through common/frame_sink.hpp (zlib, and ffmpeg at run time).
add_executable(drive drive.cpp)
target_link_libraries(drive PRIVATE mapg_torcs mapg_project_options CLI11::CLI11 ZLIB::ZLIB)

add_executable(torcs_server torcs_server.cpp)
target_link_libraries(torcs_server PRIVATE mapg_torcs mapg_project_options CLI11::CLI11)

# The simulator's benchmark lives in bench/ with the others and is built there, beside update_bench.
if(MAPG_BUILD_BENCH)
  add_executable(sim_bench ${PROJECT_SOURCE_DIR}/bench/sim_bench.cpp)
  target_link_libraries(sim_bench PRIVATE mapg_torcs mapg_project_options)
  set_target_properties(sim_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bench)
endif()
