# The helper of the CLI test scripts (cli_test.cmake, memory_budget_cli_test.cmake), included
# by each: run(<expected exit code> <regex the combined output must match> args...) runs
# ${LUCERNA} with args and fails the script, with the output, on another exit code or no match.
# The output is left in last_out for further checks.
function(run expected pattern)
  execute_process(COMMAND ${LUCERNA} ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                  ERROR_VARIABLE err TIMEOUT 300)
  if(NOT rc STREQUAL "${expected}")
    message(FATAL_ERROR "lucerna ${ARGN}: exit ${rc}, expected ${expected}\n${out}\n${err}")
  endif()
  if(NOT "${out}${err}" MATCHES "${pattern}")
    message(FATAL_ERROR "lucerna ${ARGN}: output does not match '${pattern}':\n${out}\n${err}")
  endif()
  set(last_out "${out}" PARENT_SCOPE)
endfunction()
