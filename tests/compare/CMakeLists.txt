# compare tests: synthetic pairs with known differences, the CLI, the bundled scenes end to end,
# the accepted extremes rendered both ways, the bundled suite from PNG at 4 sub-pixel bits.
stencilref_add_test(compare
    cli_test.cpp
    diagnosis_test.cpp
    e2e_test.cpp
    extremes_test.cpp
    hardening_test.cpp
    hints_test.cpp
    metrics_test.cpp
    subpixel_suite_test.cpp
)
target_link_libraries(compare_test PRIVATE stencilref::compare stencilref::raster
    stencilref::raytrace stencilref::validate OpenImageIO::OpenImageIO
    nlohmann_json::nlohmann_json)
