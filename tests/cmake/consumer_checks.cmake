# What the three consumer projects (add_subdirectory, fetch_content, find_package) check in the same words,
# included by each of them; how each one gets mapg stays in its own CMakeLists.txt, so each path is tested as a
# user would write it.

# Where consumer.cpp is, next to this file (inside a function CMAKE_CURRENT_LIST_DIR is the caller's).
set(mapg_consumer_dir ${CMAKE_CURRENT_LIST_DIR})

# As a subproject (added from `source_dir`) mapg must add none of its own tests, examples or benchmarks, no install
# rules, and must carry the project version run_consumer.cmake expects.
function(mapg_check_subproject source_dir)
  get_property(mapg_subdirs DIRECTORY ${source_dir} PROPERTY SUBDIRECTORIES)
  get_property(mapg_tests DIRECTORY ${source_dir} PROPERTY TESTS)
  if(mapg_subdirs OR mapg_tests OR MAPG_BUILD_TESTS OR MAPG_BUILD_EXAMPLES OR MAPG_BUILD_BENCH OR MAPG_INSTALL)
    message(FATAL_ERROR "mapg as a subproject added its own parts: subdirectories '${mapg_subdirs}', "
      "tests '${mapg_tests}', MAPG_BUILD_TESTS=${MAPG_BUILD_TESTS} MAPG_BUILD_EXAMPLES=${MAPG_BUILD_EXAMPLES} "
      "MAPG_BUILD_BENCH=${MAPG_BUILD_BENCH} MAPG_INSTALL=${MAPG_INSTALL}")
  endif()
  get_directory_property(mapg_version DIRECTORY ${source_dir} DEFINITION mapg_VERSION)
  if(DEFINED MAPG_EXPECTED_VERSION AND NOT mapg_version VERSION_EQUAL MAPG_EXPECTED_VERSION)
    message(FATAL_ERROR "mapg's project version is ${mapg_version}, expected ${MAPG_EXPECTED_VERSION}")
  endif()
endfunction()

# Checks that mapg::mapg imposes no compile options, then builds consumer.cpp against mapg::mapg alone, telling it
# which path (`consumer_path`) brought mapg in.
function(mapg_add_consumer consumer_path)
  # The library sets the language level only; warnings and -march are the consumer's business.
  get_target_property(mapg_options mapg::mapg INTERFACE_COMPILE_OPTIONS)
  if(mapg_options)
    message(FATAL_ERROR "mapg::mapg imposes compile options on its users: ${mapg_options}")
  endif()

  add_executable(consumer ${mapg_consumer_dir}/consumer.cpp)
  target_compile_definitions(consumer PRIVATE MAPG_CONSUMER="${consumer_path}")
  target_link_libraries(consumer PRIVATE mapg::mapg)
endfunction()
