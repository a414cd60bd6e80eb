# raytrace tests: facts about the Embree renderer checked against independent numbers.
stencilref_add_test(raytrace
    embree_test.cpp
    render_test.cpp
)
target_link_libraries(raytrace_test PRIVATE stencilref::raytrace embree TBB::tbb)
