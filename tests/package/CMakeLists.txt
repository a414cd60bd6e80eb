# A project of its own that uses an installed stencilref, as an engine's test project would:
# configured against the install prefix (-DCMAKE_PREFIX_PATH=PREFIX), never against stencilref's
# build tree. scripts/test-package.sh installs the release build and runs it; docs/install.md.
cmake_minimum_required(VERSION 3.25)
project(stencilref_consumer LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

find_package(stencilref 0.1 CONFIG REQUIRED COMPONENTS testing)
message(STATUS "stencilref ${stencilref_VERSION} from ${stencilref_DIR}")
find_package(GTest CONFIG REQUIRED)
# The pkg-config file, for projects that do not use CMake's packages.
find_package(PkgConfig REQUIRED)
pkg_check_modules(STENCILREF_PC REQUIRED IMPORTED_TARGET stencilref)

enable_testing()
set(scene "${stencilref_SCENES_DIR}/mirror-and-shadow.json")

# Both renderers and the comparison, through the package's targets.
add_executable(render_and_compare render_and_compare.cpp)
target_link_libraries(render_and_compare PRIVATE stencilref::raster stencilref::raytrace
    stencilref::compare stencilref::scenes stencilref::core)
# Exit 0: the verdict is pass or warn (an edge pixel within its budget).
add_test(NAME Consumer.RendersABundledSceneBothWaysAndTheyAgree
         COMMAND render_and_compare "${scene}")

# The GoogleTest entry point: one passing and one deliberately failing image.
add_executable(matches_test matches_test.cpp)
target_link_libraries(matches_test PRIVATE stencilref::testing stencilref::raster
    stencilref::raytrace GTest::gtest_main)
target_compile_definitions(matches_test PRIVATE STENCILREF_SCENE="${scene}")
add_test(NAME Consumer.MatchesPassesTheStencilImageAndNamesTheClassOfTheFailingOne
         COMMAND matches_test)

# compare alone, through pkg-config's flags only.
add_executable(pc_compare pc_compare.cpp)
target_link_libraries(pc_compare PRIVATE PkgConfig::STENCILREF_PC)
add_test(NAME Consumer.LinksThroughPkgConfig COMMAND pc_compare)
