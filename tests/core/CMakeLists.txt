stencilref_add_test(core
    aov_test.cpp
    atomic_file_test.cpp
    image_test.cpp
    suggest_test.cpp
)
target_link_libraries(core_test PRIVATE stencilref::core)
