# fuzz: the harnesses of the readers of untrusted files (fuzz/harness.h), built as a library that
# the regression test of the fuzzers' findings (tests/fuzz/) links too, and, with
# STENCILREF_FUZZ=ON (the `fuzz` preset; clang only), the libFuzzer targets. scripts/fuzz.sh
# builds and runs them; docs/limits.md, "Fuzzing". The harnesses need the readers only: core,
# scenes, compare and the validation report, never a renderer or the CLI.
add_library(stencilref_fuzz_harnesses harness.cpp)
add_library(stencilref::fuzz_harnesses ALIAS stencilref_fuzz_harnesses)
target_include_directories(stencilref_fuzz_harnesses PUBLIC ${PROJECT_SOURCE_DIR})
target_compile_definitions(stencilref_fuzz_harnesses PRIVATE
    STENCILREF_FUZZ_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
target_link_libraries(stencilref_fuzz_harnesses
    PRIVATE stencilref::core stencilref::scenes stencilref::compare stencilref::validate_report
            stencilref::warnings)

if(NOT STENCILREF_FUZZ)
    return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STENCILREF_FUZZ needs clang (libFuzzer): use the `fuzz` preset")
endif()

set(STENCILREF_FUZZ_SANITIZERS "-fsanitize=fuzzer,address,undefined")

# stencilref_add_fuzzer(<target> <harness>): fuzz_main.cpp calling stencilref::fuzz::<harness>,
# as the executable fuzz_<target>.
set(STENCILREF_FUZZERS "")
function(stencilref_add_fuzzer target harness)
    set(name fuzz_${target})
    add_executable(${name} fuzz_main.cpp)
    target_compile_definitions(${name} PRIVATE
        STENCILREF_FUZZ_HARNESS=stencilref::fuzz::${harness})
    target_compile_options(${name} PRIVATE ${STENCILREF_FUZZ_SANITIZERS})
    target_link_options(${name} PRIVATE ${STENCILREF_FUZZ_SANITIZERS})
    target_link_libraries(${name} PRIVATE stencilref::fuzz_harnesses stencilref::warnings)
    set(STENCILREF_FUZZERS ${STENCILREF_FUZZERS} ${name} PARENT_SCOPE)
endfunction()

stencilref_add_fuzzer(scene runScene)
stencilref_add_fuzzer(obj runObj)
stencilref_add_fuzzer(image runImage)
stencilref_add_fuzzer(report runReport)
stencilref_add_fuzzer(compare runCompare)
stencilref_add_fuzzer(merge runMerge)
stencilref_add_fuzzer(glob runGlob)

add_custom_target(fuzzers DEPENDS ${STENCILREF_FUZZERS})
