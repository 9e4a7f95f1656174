# Runs PROGRAM with the arguments ARGS (one string, split as a shell would) (cmake -P) and fails unless it exits with STATUS and its output (stdout and
# stderr together) matches the regular expression OUTPUT: a program's command line, its help and its errors.
separate_arguments(args UNIX_COMMAND "${ARGS}")
execute_process(COMMAND ${PROGRAM} ${args} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
set(text "${out}${err}")
if(NOT status STREQUAL "${STATUS}")
  message(FATAL_ERROR "${PROGRAM} ${ARGS}: exit status ${status}, expected ${STATUS}; it printed:\n${text}")
endif()
if(NOT text MATCHES "${OUTPUT}")
  message(FATAL_ERROR "${PROGRAM} ${ARGS}: the output does not match '${OUTPUT}'; it printed:\n${text}")
endif()
message(STATUS "${PROGRAM} ${ARGS}: status ${status}, output matches '${OUTPUT}'")
