# ctest driver for one consumer project (cmake -P): configure, build and run it in a fresh directory.
# Inputs: CONSUMER (find_package | find_package_mpi | add_subdirectory | fetch_content), CONSUMER_SOURCE_DIR, CONSUMER_BINARY_DIR,
#   MAPG_SOURCE_DIR, MAPG_BINARY_DIR, MAPG_VERSION, and from the mapg build: GENERATOR, GENERATOR_PLATFORM,
#   GENERATOR_TOOLSET, MAKE_PROGRAM, CXX_COMPILER, CXX_COMPILER_LAUNCHER, EIGEN3_DIR, CONFIG (may be empty).
# For find_package and find_package_mpi, the mapg build tree is first installed into <CONSUMER_BINARY_DIR>/prefix.

foreach(var IN ITEMS CONSUMER CONSUMER_SOURCE_DIR CONSUMER_BINARY_DIR MAPG_SOURCE_DIR MAPG_BINARY_DIR
                     MAPG_VERSION GENERATOR CXX_COMPILER)
  if(NOT DEFINED ${var} OR "${${var}}" STREQUAL "")
    message(FATAL_ERROR "run_consumer.cmake: ${var} is not set")
  endif()
endforeach()

function(run what)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE result OUTPUT_VARIABLE output ERROR_VARIABLE output)
  if(NOT result EQUAL 0)
    message(FATAL_ERROR "${CONSUMER} consumer: ${what} failed (${result}):\n${output}")
  endif()
  set(last_output "${output}" PARENT_SCOPE)
endfunction()

set(config_args)
if(NOT "${CONFIG}" STREQUAL "")
  set(config_args --config ${CONFIG})
endif()

file(REMOVE_RECURSE ${CONSUMER_BINARY_DIR})
file(MAKE_DIRECTORY ${CONSUMER_BINARY_DIR})
set(build_dir ${CONSUMER_BINARY_DIR}/build)

# The same toolchain and generator as the mapg build that runs this test.
set(configure_args -S ${CONSUMER_SOURCE_DIR} -B ${build_dir} -G ${GENERATOR}
  -DCMAKE_CXX_COMPILER=${CXX_COMPILER} -DMAPG_SOURCE_DIR=${MAPG_SOURCE_DIR} -DMAPG_EXPECTED_VERSION=${MAPG_VERSION})
if(GENERATOR_PLATFORM)
  list(APPEND configure_args -A ${GENERATOR_PLATFORM})
endif()
if(GENERATOR_TOOLSET)
  list(APPEND configure_args -T ${GENERATOR_TOOLSET})
endif()
if(MAKE_PROGRAM)
  list(APPEND configure_args -DCMAKE_MAKE_PROGRAM=${MAKE_PROGRAM})
endif()
if(CXX_COMPILER_LAUNCHER)
  list(APPEND configure_args -DCMAKE_CXX_COMPILER_LAUNCHER=${CXX_COMPILER_LAUNCHER})
endif()
if(EIGEN3_DIR)
  list(APPEND configure_args -DEigen3_DIR=${EIGEN3_DIR})
endif()
if(NOT "${CONFIG}" STREQUAL "")
  list(APPEND configure_args -DCMAKE_BUILD_TYPE=${CONFIG})
endif()

if(CONSUMER MATCHES "^find_package")  # find_package, find_package_mpi
  set(prefix ${CONSUMER_BINARY_DIR}/prefix)
  run("cmake --install of the mapg build tree"
    ${CMAKE_COMMAND} --install ${MAPG_BINARY_DIR} --prefix ${prefix} ${config_args})

  # Every public header is installed, and the installed package refers to no source or build tree.
  file(GLOB_RECURSE source_headers RELATIVE ${MAPG_SOURCE_DIR}/include ${MAPG_SOURCE_DIR}/include/mapg/*.hpp)
  foreach(header IN LISTS source_headers)
    if(NOT EXISTS ${prefix}/include/${header})
      message(FATAL_ERROR "find_package consumer: ${header} was not installed into ${prefix}/include")
    endif()
  endforeach()
  file(GLOB_RECURSE package_files ${prefix}/*.cmake)
  if(NOT package_files)
    message(FATAL_ERROR "find_package consumer: the install put no CMake package files under ${prefix}")
  endif()
  foreach(file IN LISTS package_files)
    file(READ ${file} text)
    foreach(tree IN ITEMS ${MAPG_SOURCE_DIR} ${MAPG_BINARY_DIR})
      string(FIND "${text}" "${tree}" at)
      if(NOT at EQUAL -1)
        message(FATAL_ERROR "find_package consumer: installed ${file} refers to ${tree}")
      endif()
    endforeach()
  endforeach()

  # Only the fresh prefix may provide mapg: no package registry, and the prefix searched first.
  list(APPEND configure_args -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF
    -DMAPG_EXPECTED_PREFIX=${prefix})
endif()

run("configure" ${CMAKE_COMMAND} ${configure_args})
run("build" ${CMAKE_COMMAND} --build ${build_dir} ${config_args})

set(program)
foreach(candidate IN ITEMS ${build_dir}/consumer ${build_dir}/consumer.exe
                           ${build_dir}/${CONFIG}/consumer ${build_dir}/${CONFIG}/consumer.exe)
  if(EXISTS ${candidate} AND NOT IS_DIRECTORY ${candidate})
    set(program ${candidate})
    break()
  endif()
endforeach()
if(NOT program)
  message(FATAL_ERROR "${CONSUMER} consumer: the build produced no 'consumer' program in ${build_dir}")
endif()
run("running the program" ${program})
if(NOT last_output MATCHES "mapg consumer \\(${CONSUMER}\\): ok")
  message(FATAL_ERROR "${CONSUMER} consumer: unexpected output:\n${last_output}")
endif()
message(STATUS "${last_output}")
