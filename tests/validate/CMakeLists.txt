# validate tests: the vocabulary of scene expectations.
stencilref_add_test(validate
    expectations_test.cpp
)
target_link_libraries(validate_test PRIVATE stencilref::validate stencilref::scenes)
