# validate tests: the schema and vocabulary of scene expectations, the report's JSON round trip
# and errors, merging shards, the writers' escaping and structure, and the page itself in headless
# Chromium (skipped where it is not installed).
stencilref_add_test(validate TIMEOUT 120
    expectation_schema_test.cpp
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

# The hostile-input probe: about 150 cases of the hardening issue's ten kinds (shell code in
# names, paths out of the report, outputs that are inputs, interrupted and concurrent runs, full
# disks, false passes, hangs, broken formats, messages, other tools' PNGs) run against the built
# stencilref in a scratch folder, each checked for its exit code, the files it may change and
# its message. Cases that need root (a tmpfs) or oiiotool are skipped without them.
add_test(NAME Validate.HostileProbe
         COMMAND /usr/bin/python3 "${PROJECT_SOURCE_DIR}/tests/hostile/probe.py"
                 "$<TARGET_FILE:stencilref>")
set_tests_properties(Validate.HostileProbe PROPERTIES
    LABELS validate TIMEOUT 300
    ENVIRONMENT STENCILREF_PLUGIN_DIR=${STENCILREF_PLUGIN_BUILD_DIR})
