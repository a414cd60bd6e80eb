# cmake -DPROGRAM=FILE (-DARGUMENT=TEXT | -DARGUMENTS=LIST) -DREGEX=RE [-DEXIT=N] [-DSTREAM=stderr]
#       -P expect_output.cmake
# Runs PROGRAM with ARGUMENT (one argument) or ARGUMENTS (a CMake list; $<SEMICOLON> in
# add_test) and fails unless it exits N (default 0) and its standard output (with
# STREAM=stderr, its standard error) matches RE. CTest's PASS_REGULAR_EXPRESSION on its own
# would ignore the exit code.
if(NOT DEFINED ARGUMENTS)
    set(ARGUMENTS "${ARGUMENT}")
endif()
if(NOT DEFINED EXIT)
    set(EXIT 0)
endif()
execute_process(COMMAND "${PROGRAM}" ${ARGUMENTS}
                RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT status STREQUAL "${EXIT}")
    message(FATAL_ERROR "${PROGRAM} exited with ${status}, expected ${EXIT}")
endif()
if(STREAM STREQUAL "stderr")
    set(out "${err}")
endif()
if(NOT out MATCHES "${REGEX}")
    message(FATAL_ERROR "the output does not match '${REGEX}'")
endif()
