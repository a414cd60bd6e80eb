# testing tests: the GoogleTest entry point (testing/testing.h) on hand-made images whose failing
# pixels are known, and on a bundled scene whose expect block names the class a variant shows.
stencilref_add_test(testing
    matches_test.cpp
)
target_link_libraries(testing_test PRIVATE stencilref::testing stencilref::raster
    stencilref::raytrace stencilref::scenes)
