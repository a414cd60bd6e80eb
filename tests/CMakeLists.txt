# One GoogleTest executable per module, labelled by module in CTest.
find_package(GTest CONFIG REQUIRED)
include(GoogleTest)

# Render tests write the images they compared here when they fail.
set(STENCILREF_TEST_OUTPUT_DIR "${PROJECT_BINARY_DIR}/test-output")

# stencilref_add_test(<module> [TIMEOUT <seconds>] <sources>...): tests/<module>/ as
# `<module>_test`; TIMEOUT applies to each of its tests.
function(stencilref_add_test module)
    cmake_parse_arguments(PARSE_ARGV 1 arg "" "TIMEOUT" "")
    # The tests run from tests/<module>/: they find the OpenImageIO plugin by its variable.
    set(properties LABELS ${module} ENVIRONMENT STENCILREF_PLUGIN_DIR=${STENCILREF_PLUGIN_BUILD_DIR})
    if(arg_TIMEOUT)
        list(APPEND properties TIMEOUT ${arg_TIMEOUT})
    endif()
    add_executable(${module}_test ${arg_UNPARSED_ARGUMENTS})
    target_link_libraries(${module}_test PRIVATE GTest::gtest GTest::gtest_main
        nlohmann_json::nlohmann_json stencilref::warnings)
    target_include_directories(${module}_test PRIVATE ${PROJECT_SOURCE_DIR})
    target_compile_definitions(${module}_test PRIVATE
        STENCILREF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
        STENCILREF_TEST_OUTPUT_DIR="${STENCILREF_TEST_OUTPUT_DIR}"
        STENCILREF_CLI="$<TARGET_FILE:stencilref>")
    # GoogleTest's and nlohmann-json's headers, parsed once per test executable.
    target_precompile_headers(${module}_test PRIVATE <gtest/gtest.h> <nlohmann/json.hpp>)
    add_dependencies(${module}_test stencilref)
    gtest_discover_tests(${module}_test
        PROPERTIES ${properties}
        DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(core)
add_subdirectory(scenes)
add_subdirectory(raytrace)
add_subdirectory(raster)
add_subdirectory(cli)
add_subdirectory(compare)
add_subdirectory(validate)
add_subdirectory(fuzz)
add_subdirectory(testing)

# End to end, through the example program: on the lecture's demo the stencil rasterizer and the
# one-level ray-traced reference agree on every pixel within 3/255 (sRGB), and compare passes
# them (exit 0).
add_test(NAME Example.StencilRasterMatchesRayTracedDemo
         COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:render_both>
                 "-DARGUMENT=${PROJECT_SOURCE_DIR}/scenes/demo.json"
                 "-DREGEX=: 0 of 307200 pixels differ by more than 3/255"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/support/expect_output.cmake")
set_tests_properties(Example.StencilRasterMatchesRayTracedDemo PROPERTIES LABELS examples)

# The main job's suite: every bundled scene as its expect block says, and every fresh reference
# equal to its golden (exactly on the goldens' CPU ISA and Embree version, else within the
# thresholds).
add_test(NAME Validate.BundledSuiteIsAsExpectedAndMatchesTheGoldens
         COMMAND stencilref validate "${PROJECT_SOURCE_DIR}/scenes" --check-goldens -q
                 --out "${STENCILREF_TEST_OUTPUT_DIR}/bundled-suite")
set_tests_properties(Validate.BundledSuiteIsAsExpectedAndMatchesTheGoldens PROPERTIES
    LABELS validate TIMEOUT 1200)

# validate --bundled from the build tree: the scenes are found beside the executable as they are
# when installed (cmake/StencilrefInstall.cmake links them there), and the suite exits 0; without
# scenes or --bundled the command says what it expected and exits 2.
add_test(NAME Validate.BundledFindsTheScenesBesideTheExecutable
         COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:stencilref>
                 "-DARGUMENTS=validate$<SEMICOLON>--bundled$<SEMICOLON>--only$<SEMICOLON>mirror-and-shadow$<SEMICOLON>--out$<SEMICOLON>${STENCILREF_TEST_OUTPUT_DIR}/bundled-flag"
                 "-DREGEX=validate: 3 rows: 3 pass, 0 fail, 0 error"
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/support/expect_output.cmake")
set_tests_properties(Validate.BundledFindsTheScenesBesideTheExecutable PROPERTIES
    LABELS validate)
add_test(NAME Validate.WithoutScenesOrBundledIsAnError
         COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:stencilref>
                 "-DARGUMENTS=validate$<SEMICOLON>--out$<SEMICOLON>${STENCILREF_TEST_OUTPUT_DIR}/no-scenes"
                 "-DREGEX=^stencilref: error: validate: expected scene files or folders, or --bundled"
                 -DEXIT=2 -DSTREAM=stderr
                 -P "${CMAKE_CURRENT_SOURCE_DIR}/support/expect_output.cmake")
set_tests_properties(Validate.WithoutScenesOrBundledIsAnError PROPERTIES LABELS validate)
