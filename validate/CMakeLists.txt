# validate: the validation suite, its expectations and the CI report (validate/validate.h,
# validate/report.h).
add_library(stencilref_validate
    expectations.cpp
    report.cpp
    report_html.cpp
    report_json.cpp
    report_junit.cpp
    report_summary.cpp
    report_text.cpp
    suite.cpp
)
add_library(stencilref::validate ALIAS stencilref_validate)
target_link_libraries(stencilref_validate
    PUBLIC stencilref::core stencilref::scenes
    PRIVATE stencilref::compare stencilref::raster stencilref::raytrace nlohmann_json::nlohmann_json
            OpenImageIO::OpenImageIO
            fmt::fmt TBB::tbb stencilref::warnings)
