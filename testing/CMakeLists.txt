# testing: compare's verdict and diagnosis as a GoogleTest assertion (testing/testing.h),
# header-only, for engines' own tests: stencilref::testing.
add_library(stencilref_testing INTERFACE)
add_library(stencilref::testing ALIAS stencilref_testing)
target_sources(stencilref_testing INTERFACE FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR}
    FILES testing.h)
target_link_libraries(stencilref_testing INTERFACE stencilref::compare stencilref::core
    GTest::gtest)
