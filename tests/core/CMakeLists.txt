stencilref_add_test(core
    image_test.cpp
)
target_link_libraries(core_test PRIVATE stencilref::core)
