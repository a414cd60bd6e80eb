cmake_minimum_required(VERSION 3.25)
project(stencilref VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(STENCILREF_BUILD_TESTS "Build the GoogleTest suites" ON)
# libFuzzer harnesses of the file readers (fuzz/; clang only, the `fuzz` preset, scripts/fuzz.sh).
option(STENCILREF_FUZZ "Build the libFuzzer harnesses in fuzz/" OFF)

# Every dependency is a Debian 12 package (scripts/install-deps.sh); nothing is downloaded.
find_package(glm CONFIG REQUIRED)
find_package(nlohmann_json 3.11 CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(TinyGLTF CONFIG REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)
find_package(PNG REQUIRED)
# Debian 12's OpenImageIO config names /usr/include/opencv4 (from its OpenCV plugin) although
# libopenimageio-dev does not depend on OpenCV; keep only the include folders that exist.
get_target_property(_oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
set(_oiio_existing "")
foreach(_dir IN LISTS _oiio_includes)
    if(EXISTS "${_dir}")
        list(APPEND _oiio_existing "${_dir}")
    endif()
endforeach()
set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_existing}")
# OpenImageIO's headers alone, for its inline SIMD and colour functions. Only the OpenImageIO
# plugin (core/) links the library itself, so that no other command loads it
# (docs/architecture.md). Used at build time only: the installed libraries' users need nothing
# of it, so the libraries link it as $<BUILD_INTERFACE:...>.
add_library(stencilref_oiio_headers INTERFACE)
target_include_directories(stencilref_oiio_headers INTERFACE "${_oiio_existing}")
target_link_libraries(stencilref_oiio_headers INTERFACE Imath::Imath)
add_library(stencilref::oiio_headers ALIAS stencilref_oiio_headers)
find_package(embree 3 CONFIG REQUIRED)
find_package(TBB CONFIG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

# __FILE__ (in STENCILREF_CHECK's messages) names a source by its path in the repository, so
# that no binary, installed or not, holds the folder it was built in.
add_compile_options(-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)

# One INTERFACE target carries the warning flags; every target of ours links it.
add_library(stencilref_warnings INTERFACE)
target_compile_options(stencilref_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                     -Wconversion -Wno-sign-conversion)
add_library(stencilref::warnings ALIAS stencilref_warnings)

# Headers are included from the project root: #include "scenes/scenes.h".
set(STENCILREF_VERSION_STRING "${PROJECT_VERSION}")

add_subdirectory(core)
add_subdirectory(scenes)
add_subdirectory(raytrace)
add_subdirectory(raster)
add_subdirectory(compare)
add_subdirectory(validate)
add_subdirectory(cli)
add_subdirectory(examples)
# The fuzz harnesses: run by the fuzzers (STENCILREF_FUZZ) and by the test of their findings.
if(STENCILREF_BUILD_TESTS OR STENCILREF_FUZZ)
    add_subdirectory(fuzz)
endif()

if(STENCILREF_BUILD_TESTS)
    enable_testing()
    find_package(GTest CONFIG REQUIRED)
    # junit.xml's schema test parses the file (tests only: the writer needs no XML library).
    find_package(pugixml CONFIG REQUIRED)
    add_subdirectory(testing)
    add_subdirectory(tests)
endif()

# Install rules, the CMake package, pkg-config and the Debian package (docs/install.md).
list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(StencilrefInstall)
