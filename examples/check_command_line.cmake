# Runs an example with a command line and checks its exit code and what it printed (stdout and
# stderr together) against a regular expression: ctest's PASS_REGULAR_EXPRESSION alone would
# ignore the exit code. Used by the cli_* tests in examples/CMakeLists.txt.
#   cmake -DPROGRAM=<exe> -DARGUMENTS=<a|b|c> -DEXIT_CODE=<n> -DMATCH=<regex> [-DREFUSE=<regex>] -P check_command_line.cmake
string(REPLACE "|" ";" arguments "${ARGUMENTS}")
execute_process(COMMAND ${PROGRAM} ${arguments} RESULT_VARIABLE code OUTPUT_VARIABLE out ERROR_VARIABLE err
                TIMEOUT 60)
set(printed "${out}${err}")
if(NOT code STREQUAL "${EXIT_CODE}")
  message(FATAL_ERROR "${PROGRAM} ${arguments}: exit code ${code}, expected ${EXIT_CODE}; printed:\n${printed}")
endif()
if(NOT printed MATCHES "${MATCH}")
  message(FATAL_ERROR "${PROGRAM} ${arguments}: output does not match '${MATCH}'; printed:\n${printed}")
endif()
if(DEFINED REFUSE AND printed MATCHES "${REFUSE}")
  message(FATAL_ERROR "${PROGRAM} ${arguments}: output matches '${REFUSE}'; printed:\n${printed}")
endif()
