# cmake -DCOMMAND="exe;args" -DEXPECT_STATUS=N -DEXPECT_REGEX=re -P RunAndCheck.cmake
# Runs COMMAND and fails unless it exits with EXPECT_STATUS and its output
# (stdout and stderr together) matches EXPECT_REGEX.
execute_process(COMMAND ${COMMAND} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 300)
set(all "${out}${err}")
message("${all}")
if(NOT "${status}" STREQUAL "${EXPECT_STATUS}")
  message(FATAL_ERROR "exit status ${status}, expected ${EXPECT_STATUS}")
endif()
if(NOT "${all}" MATCHES "${EXPECT_REGEX}")
  message(FATAL_ERROR "output does not match '${EXPECT_REGEX}'")
endif()
