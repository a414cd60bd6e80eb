# cmake -DPROGRAM=FILE -DARGUMENT=TEXT -DREGEX=RE -P expect_output.cmake: runs PROGRAM ARGUMENT
# and fails unless it exits 0 and its output matches RE. CTest's PASS_REGULAR_EXPRESSION on its
# own would ignore the exit code.
execute_process(COMMAND "${PROGRAM}" "${ARGUMENT}"
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT status STREQUAL "0")
    message(FATAL_ERROR "${PROGRAM} exited with ${status}, expected 0")
endif()
if(NOT out MATCHES "${REGEX}")
    message(FATAL_ERROR "the output does not match '${REGEX}'")
endif()
