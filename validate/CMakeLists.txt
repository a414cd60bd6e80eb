# validate: the validation suite, its expectations and the CI report (validate/validate.h,
# validate/report.h).

# The report on its own (its model, its writers and report.json's reader, for `merge`): it needs
# neither renderer, so the report fuzzer (fuzz/) builds without raster and raytrace.
add_library(stencilref_validate_report
    report.cpp
    report_html.cpp
    report_json.cpp
    report_junit.cpp
    report_summary.cpp
    report_text.cpp
    merge_files.cpp
    report_folder.cpp
    row_folders.cpp
    selection.cpp
)
add_library(stencilref::validate_report ALIAS stencilref_validate_report)
target_link_libraries(stencilref_validate_report
    PUBLIC stencilref::core
    PRIVATE stencilref::compare nlohmann_json::nlohmann_json fmt::fmt stencilref::warnings)

# The suite: renders every scene both ways and checks its expectations.
add_library(stencilref_validate
    expectations.cpp
    detail/goldens.cpp
    detail/job_pool.cpp
    detail/judge.cpp
    detail/machine.cpp
    suite.cpp
)
add_library(stencilref::validate ALIAS stencilref_validate)
target_link_libraries(stencilref_validate
    PUBLIC stencilref::core stencilref::scenes stencilref::validate_report stencilref::compare
    PRIVATE stencilref::raster stencilref::raytrace nlohmann_json::nlohmann_json
            $<BUILD_INTERFACE:stencilref::oiio_headers> fmt::fmt TBB::tbb stencilref::warnings)
