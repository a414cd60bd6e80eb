# raytrace tests: facts about the Embree renderer checked against independent numbers.
stencilref_add_test(raytrace
    embree_test.cpp
    render_test.cpp
    shade_test.cpp
)
target_link_libraries(raytrace_test PRIVATE stencilref::raytrace embree TBB::tbb
                                            OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
# As raytrace itself: the shading test compares float with SIMD lanes bit for bit.
target_compile_options(raytrace_test PRIVATE -ffp-contract=off)
