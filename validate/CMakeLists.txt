# validate: the validation suite, its expectations and the CI report (validate/validate.h,
# validate/report.h).

# The report page's files (validate/report/), embedded at build time (validate/embed_page.cmake).
set(STENCILREF_REPORT_PAGE
    ${CMAKE_CURRENT_SOURCE_DIR}/report/index.html
    ${CMAKE_CURRENT_SOURCE_DIR}/report/report.css
    ${CMAKE_CURRENT_SOURCE_DIR}/report/report.js
)
set(STENCILREF_REPORT_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/include)
add_custom_command(
    OUTPUT ${STENCILREF_REPORT_GENERATED}/validate/generated/report_page.h
    COMMAND ${CMAKE_COMMAND}
            -DOUTPUT=${STENCILREF_REPORT_GENERATED}/validate/generated/report_page.h
            -DPAGE=${CMAKE_CURRENT_SOURCE_DIR}/report/index.html
            -DCSS=${CMAKE_CURRENT_SOURCE_DIR}/report/report.css
            -DJS=${CMAKE_CURRENT_SOURCE_DIR}/report/report.js
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
    DEPENDS ${STENCILREF_REPORT_PAGE} ${CMAKE_CURRENT_SOURCE_DIR}/embed_page.cmake
    COMMENT "Embedding the report page"
    VERBATIM)

# The report on its own (its model, its writers and report.json's reader, for `merge`): it needs
# neither renderer, so the report fuzzer (fuzz/) builds without raster and raytrace.
add_library(stencilref_validate_report
    report.cpp
    report_html.cpp
    report_json.cpp
    report_junit.cpp
    report_summary.cpp
    report_text.cpp
    report_thumbnails.cpp
    ${STENCILREF_REPORT_GENERATED}/validate/generated/report_page.h
    merge_files.cpp
    report_folder.cpp
    row_folders.cpp
    selection.cpp
)
target_include_directories(stencilref_validate_report PRIVATE ${STENCILREF_REPORT_GENERATED})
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
    validate.cpp
)
add_library(stencilref::validate ALIAS stencilref_validate)
target_link_libraries(stencilref_validate
    PUBLIC stencilref::core stencilref::scenes stencilref::validate_report stencilref::compare
    PRIVATE stencilref::raster stencilref::raytrace nlohmann_json::nlohmann_json
            $<BUILD_INTERFACE:stencilref::oiio_headers> fmt::fmt TBB::tbb stencilref::warnings)
