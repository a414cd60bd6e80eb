# fuzz tests: every input the fuzzers found a problem with (fuzz/regressions/<target>/) runs
# through the same harness again, in the normal builds, without libFuzzer.
stencilref_add_test(fuzz TIMEOUT 300
    regressions_test.cpp
)
target_link_libraries(fuzz_test PRIVATE stencilref::fuzz_harnesses)
