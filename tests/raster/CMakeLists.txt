# raster tests: the DepthStencilState truth table, the GL resources' errors, the protections'
# artifacts, the drivers, the shaders' injected constants, the variant's name, the row order, the
# bench's timed frames, the CLI.
stencilref_add_test(raster
    bench_test.cpp
    depth_stencil_test.cpp
    gl_resources_test.cpp
    protections_test.cpp
    raster_cli_test.cpp
    raster_test.cpp
    row_order_test.cpp
    shaders_test.cpp
    subpixel_test.cpp
)
target_link_libraries(raster_test PRIVATE stencilref::raster nlohmann_json::nlohmann_json)
