# fuzz: libFuzzer harnesses of the readers of untrusted files (STENCILREF_FUZZ=ON, the `fuzz`
# preset; clang only). scripts/fuzz.sh builds and runs them; docs/limits.md, "Fuzzing".
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STENCILREF_FUZZ needs clang (libFuzzer): use the `fuzz` preset")
endif()

set(STENCILREF_FUZZ_SANITIZERS "-fsanitize=fuzzer,address,undefined")

# stencilref_add_fuzzer(<name> <libraries>...): fuzz/<name>.cpp as the executable <name>.
function(stencilref_add_fuzzer name)
    add_executable(${name} ${name}.cpp)
    target_compile_options(${name} PRIVATE ${STENCILREF_FUZZ_SANITIZERS})
    target_link_options(${name} PRIVATE ${STENCILREF_FUZZ_SANITIZERS})
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PRIVATE ${ARGN} stencilref::warnings)
endfunction()

stencilref_add_fuzzer(fuzz_scene stencilref::scenes)
target_compile_definitions(fuzz_scene PRIVATE
    STENCILREF_FUZZ_SCENES_DIR="${PROJECT_SOURCE_DIR}/scenes")
stencilref_add_fuzzer(fuzz_obj stencilref::scenes)
stencilref_add_fuzzer(fuzz_image stencilref::core)
stencilref_add_fuzzer(fuzz_report stencilref::validate)

add_custom_target(fuzzers DEPENDS fuzz_scene fuzz_obj fuzz_image fuzz_report)
