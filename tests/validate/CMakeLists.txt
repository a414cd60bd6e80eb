# validate tests: the vocabulary of scene expectations, the report's JSON round trip and errors,
# merging shards, the writers' escaping and structure, and the page itself in headless Chromium
# (skipped where it is not installed).
stencilref_add_test(validate TIMEOUT 120
    expectations_test.cpp
    hardening_test.cpp
    junit_schema_test.cpp
    report_browser_test.cpp
    report_json_test.cpp
    report_writers_test.cpp
    suite_test.cpp
)
target_link_libraries(validate_test PRIVATE stencilref::validate stencilref::scenes
    stencilref::compare stencilref::core nlohmann_json::nlohmann_json pugixml::pugixml)
