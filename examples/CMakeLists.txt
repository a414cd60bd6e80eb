# One short commented program that uses the C++ API the way the CLI does.
add_executable(render_both render_both.cpp)
target_link_libraries(render_both PRIVATE
    stencilref::compare stencilref::raster stencilref::raytrace stencilref::scenes stencilref::core stencilref::warnings)
