# mapg's unit tests: Catch2 binaries built from tests/test_*.cpp, each test case registered with ctest.
find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Catch2's main, compiled once for every test binary here and in the subdirectories.
add_library(mapg_test_main STATIC main.cpp)
target_link_libraries(mapg_test_main PUBLIC Catch2::Catch2)

# ASan and UBSan for the test binaries (mapg_test_sanitizers, MAPG_SANITIZE_TESTS): tests/cmake/sanitizers.cmake.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/sanitizers.cmake)

file(GLOB MAPG_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(REMOVE_ITEM MAPG_TEST_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/test_learning.cpp)
# The unit tests that train agents for thousands of steps: a binary of their own, at -O1 (tests/cmake/sanitizers.cmake;
# in mapg_tests the linker could keep the -O0 copies of the templates they share with the other sources).
set(MAPG_TRAINING_TEST_SOURCES test_checkpoint.cpp test_guide.cpp test_train.cpp)
list(TRANSFORM MAPG_TRAINING_TEST_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(REMOVE_ITEM MAPG_TEST_SOURCES ${MAPG_TRAINING_TEST_SOURCES})
add_executable(mapg_tests ${MAPG_TEST_SOURCES})
add_executable(mapg_training_tests ${MAPG_TRAINING_TEST_SOURCES})
mapg_compile_optimized(${MAPG_TRAINING_TEST_SOURCES})
foreach(binary mapg_tests mapg_training_tests)
  target_link_libraries(${binary} PRIVATE mapg::mapg mapg_test_main mapg_project_options mapg_test_sanitizers)
  # test_experiment_file.cpp and test_process.cpp check the experiment runner's file format and the programs'
  # process helper (examples/experiment/, examples/common/).
  target_include_directories(${binary} PRIVATE ${PROJECT_SOURCE_DIR}/examples)
  target_compile_definitions(${binary} PRIVATE MAPG_EXPERIMENTS_DIR="${PROJECT_SOURCE_DIR}/examples/experiments")
  # -w NoTests: a ctest entry whose filter matches no test case fails instead of passing silently.
  catch_discover_tests(${binary} EXTRA_ARGS -w NoTests)
endforeach()

# The learning checks (agents trained on Pendulum, tests/test_learning.cpp): a binary of their own, without
# sanitizers, so that they run at full speed.
add_executable(mapg_learning_tests test_learning.cpp)
target_link_libraries(mapg_learning_tests PRIVATE mapg::mapg mapg_test_main mapg_project_options)
target_include_directories(mapg_learning_tests PRIVATE ${PROJECT_SOURCE_DIR}/examples)
catch_discover_tests(mapg_learning_tests EXTRA_ARGS -w NoTests PROPERTIES LABELS "learning")

# The allocation tests (every heap allocation counted around updates and env steps), a binary of their own:
# tests/allocation/. They interpose malloc, so a sanitizer build leaves them out (MAPG_ALLOCATION_TESTS, CMakeLists.txt).
if(MAPG_ALLOCATION_TESTS)
  add_subdirectory(allocation)
else()
  message(STATUS "mapg: MAPG_ALLOCATION_TESTS is OFF; the allocation tests are left out")
endif()

# Header self-containment, the compile-fail test and the CMake consumer projects.
include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/checks.cmake OPTIONAL)

# The README's usage example is examples/quickstart.cpp, verbatim; when examples are built, it runs.
add_test(NAME readme.example
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md
    -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/quickstart.cpp -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_readme.cmake)
set_tests_properties(readme.example PROPERTIES LABELS "checks")
# docs/guide.md §9, §10 and §11 show these files of examples/guide/ verbatim; test_guide.cpp,
# test_custom_network.cpp and tests/programs compile and run them.
foreach(example point_mass residual_actor point_mass_entry gaussian_mapg_entry)
  add_test(NAME docs.guide_${example}
    COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/docs/guide.md
      -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/guide/${example}.hpp -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_readme.cmake)
  set_tests_properties(docs.guide_${example} PROPERTIES LABELS "checks")
endforeach()
# docs/distributed.md shows examples/distributed/data_parallel_pendulum.hpp verbatim; tests/mpi compiles and runs it.
add_test(NAME docs.distributed_example
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/docs/distributed.md
    -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/distributed/data_parallel_pendulum.hpp
    -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/check_readme.cmake)
set_tests_properties(docs.distributed_example PROPERTIES LABELS "checks")
# docs/guarantees.md cites tests as the evidence of each promise: every test it names must exist.
add_test(NAME docs.guarantees_tests_exist
  COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_test_names.py
    ${PROJECT_SOURCE_DIR}/docs/guarantees.md ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(docs.guarantees_tests_exist PROPERTIES LABELS "checks")
# The committed records under results/ name no path of the machine that made them.
add_test(NAME docs.records_name_no_machine_path
  COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_records.py ${PROJECT_SOURCE_DIR}/results)
set_tests_properties(docs.records_name_no_machine_path PROPERTIES LABELS "checks")
# The report script (tables and figures of an experiment directory) on a synthetic experiment.
add_test(NAME example.experiment_report
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/test_experiment_report.py
    ${PROJECT_SOURCE_DIR}/scripts/experiment_report.py ${CMAKE_CURRENT_BINARY_DIR}/experiment_report)
set_tests_properties(example.experiment_report PROPERTIES LABELS "examples")
# train's learning-curve script on a synthetic run: the title from config.json, eval_curve.csv drawn, bad input refused.
add_test(NAME example.plot_learning_curve
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/test_plot_learning_curve.py
    ${PROJECT_SOURCE_DIR}/scripts/plot_learning_curve.py ${CMAKE_CURRENT_BINARY_DIR}/plot_learning_curve)
set_tests_properties(example.plot_learning_curve PROPERTIES LABELS "examples")
# scripts/reproduce.sh: its refusals, its report of a runner's failure and the records it offers for reuse, with a
# stand-in runner.
add_test(NAME example.reproduce_script
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/reproduce_script.sh ${PROJECT_SOURCE_DIR}/scripts/reproduce.sh
    ${CMAKE_CURRENT_BINARY_DIR}/reproduce_script)
set_tests_properties(example.reproduce_script PROPERTIES LABELS "examples")
# The report's statistics over runs (scripts/rl_stats.py): its unit tests, and the report's tables of them on a
# synthetic experiment. Both need numpy (Debian's python3-numpy) and are skipped without it.
foreach(script rl_stats report_statistics)
  add_test(NAME example.${script} COMMAND /usr/bin/python3 -B ${PROJECT_SOURCE_DIR}/scripts/test_${script}.py)
  set_tests_properties(example.${script} PROPERTIES LABELS "examples" SKIP_RETURN_CODE 77)
endforeach()
if(MAPG_BUILD_EXAMPLES)
  add_test(NAME example.quickstart COMMAND quickstart)
  add_test(NAME example.train_resume
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/train_resume.sh $<TARGET_FILE:train>
      ${CMAKE_CURRENT_BINARY_DIR}/train_resume)
  set_tests_properties(example.train_resume PROPERTIES LABELS "examples")
  # Checkpoint paths train could not use are refused before it trains, leaving nothing behind.
  add_test(NAME example.train_refusals
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/train_refusals.sh $<TARGET_FILE:train>
      ${CMAKE_CURRENT_BINARY_DIR}/train_refusals)
  set_tests_properties(example.train_refusals PROPERTIES LABELS "examples")
  add_test(NAME example.train_config_rerun
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/train_config_rerun.sh $<TARGET_FILE:train>
      ${CMAKE_CURRENT_BINARY_DIR}/train_config_rerun)
  set_tests_properties(example.train_config_rerun PROPERTIES LABELS "examples")
  add_test(NAME example.train_evaluation_protocol
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/train_evaluation_protocol.sh $<TARGET_FILE:train>
      ${CMAKE_CURRENT_BINARY_DIR}/train_evaluation_protocol)
  set_tests_properties(example.train_evaluation_protocol PROPERTIES LABELS "examples")
  # train's command line: every setting a flag, refusals that name the flag and the value, docs/settings.md.
  include(${CMAKE_CURRENT_SOURCE_DIR}/cmake/command_line_tests.cmake)
  mapg_command_line_test(example.train_help train "--env pendulum --algo td3 --help" 0
    "--agent\\.target_noise.*--noise\\.sigma.*--train\\.uniform_warmup")
  mapg_command_line_test(example.train_bad_bound train "--agent.tau=1.5" 2 "train: --agent\\.tau: must be in \\(0, 1\\] \\(got 1\\.5\\)")
  mapg_command_line_test(example.train_bad_type train "--agent.actor_hidden 64,x" 2 "--agent\\.actor_hidden: expects")
  mapg_command_line_test(example.train_unknown_flag train "--agent.taux 1" 2
    "train: --agent\\.taux: no such flag; did you mean --agent\\.tau\\?")
  # An unknown flag is named with the nearest flag: one a few edits away, or the setting it names without its part.
  mapg_command_line_test(example.train_flag_without_part train "--algo ddpg --critic_l2=0.1" 2
    "train: --critic_l2: no such flag; did you mean --agent\\.critic_l2\\?")
  mapg_command_line_test(example.train_flag_far train "--agent.obs_norm_clip 5" 2
    "train: --agent\\.obs_norm_clip: no such flag\nRun with --help")
  mapg_command_line_test(example.experiment_near_flag mapg-experiment
    "${CMAKE_CURRENT_SOURCE_DIR}/examples/tiny-experiment.json --job 2" 2
    "mapg-experiment: --job: no such flag; did you mean --jobs\\?")
  mapg_command_line_test(example.train_bad_relation train "--batch 64 --agent.replay_capacity 10" 2
    "--agent\\.replay_capacity: must hold at least one batch")
  # A3C has no warm-up: train.warmup_steps (1000 by default) need not be below its train.steps.
  mapg_command_line_test(example.train_a3c_short train "--algo a3c --steps 1000 --dry-run" 0 "\"steps\": 1000")
  mapg_command_line_test(example.train_bad_name train "--algo ppo" 2 "--agent\\.name: must be one of mapg, ddpg")
  mapg_settings_table_test(docs.train_settings train "--settings-doc" docs/settings.md)
  # Presets: the resolved values in config.json with the preset's name; a flag after it wins; unknown names refused.
  mapg_command_line_test(example.train_preset train "--algo ddpg --preset baselines2018 --agent.critic_l2 0.5 --dry-run" 0
    "\"preset\": \"baselines2018\".*\"tau\": 0\\.01.*\"layer_norm\": true.*\"critic_l2\": 0\\.5.*\"dt\": 0\\.01.*\"updates_per_step\": 50")
  mapg_command_line_test(example.train_bad_preset train "--preset baselines" 2
    "train: --preset: no preset is called 'baselines'; the presets are baselines2018, ddpg_paper, td3_modern")
  mapg_command_line_test(example.train_list_presets train "--list-presets" 0 "baselines2018 .*ddpg_paper .*td3_modern ")
  add_test(NAME example.experiment_runner
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/experiment_runner.sh $<TARGET_FILE:mapg-experiment>
      $<TARGET_FILE:train> ${CMAKE_CURRENT_SOURCE_DIR}/examples/tiny-experiment.json
      ${CMAKE_CURRENT_BINARY_DIR}/experiment_runner ${PROJECT_SOURCE_DIR}/scripts/collect_results.py)
  set_tests_properties(example.experiment_runner PROPERTIES LABELS "examples")
  # Mistakes of an experiment file refused before anything runs; a failed run summed up by train's error line.
  add_test(NAME example.experiment_refusals
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/experiment_refusals.sh $<TARGET_FILE:mapg-experiment>
      $<TARGET_FILE:train> ${CMAKE_CURRENT_BINARY_DIR}/experiment_refusals)
  set_tests_properties(example.experiment_refusals PROPERTIES LABELS "examples")
  set_tests_properties(example.quickstart PROPERTIES
    LABELS "examples" PASS_REGULAR_EXPRESSION "mean ± 3σ over 100 episodes")
endif()

# The MuJoCo adapter and task tests (mapg_mujoco_tests), when MuJoCo is installed.
include(${PROJECT_SOURCE_DIR}/examples/mujoco/find_mujoco.cmake)
# A run keeps its agent, and rollout --run replays its evaluation, for every algorithm and env (rollout is built
# with MuJoCo).
if(MAPG_BUILD_EXAMPLES AND mujoco_FOUND)
  add_test(NAME example.rollout_run
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/rollout_run.sh $<TARGET_FILE:train> $<TARGET_FILE:rollout>
      ${CMAKE_CURRENT_BINARY_DIR}/rollout_run)
  set_tests_properties(example.rollout_run PROPERTIES LABELS "examples")
  # Frames drawn headless: MuJoCo's renderer on Mesa's EGL.
  add_test(NAME example.rollout_frames
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/examples/rollout_frames.sh $<TARGET_FILE:rollout>
      ${CMAKE_CURRENT_BINARY_DIR}/rollout_frames $<TARGET_FILE:train>)
  set_tests_properties(example.rollout_frames PROPERTIES LABELS "examples")
endif()
if(mujoco_FOUND)
  add_subdirectory(mujoco)
else()
  message(STATUS "mapg: MuJoCo not found (install libmujoco-dev); skipping the MuJoCo tests")
endif()
add_subdirectory(tsan)

# The data-parallel tests over MPI (tests/mpi/), when mapg::mpi exists.
if(MAPG_HAS_MPI)
  add_subdirectory(mpi)
else()
  message(STATUS "mapg: no MPI; skipping the mpi tests")
endif()

# The TORCS-style simulator and SCR protocol tests (examples/torcs), their own binary.
add_subdirectory(torcs)

# The libFuzzer targets of fuzz/, built with clang apart from this build and run for a bounded time (label fuzz).
add_subdirectory(fuzz)

# The programs' settings, flags and records (examples/common, examples/train), their own binary.
if(MAPG_BUILD_EXAMPLES)
  add_subdirectory(programs)
endif()
