# The Debian packages (`cpack -G DEB` in the build folder; docs/install.md), one per install
# component:
#   stencilref         the executable, the bundled scenes and the docs (Runtime); its Depends are
#                      computed by dpkg-shlibdeps from what the executable links
#   libstencilref-dev  the headers, the libraries and the CMake and pkg-config files
#                      (Development); it depends on the -dev packages the libraries link
# Both install under /usr.

set(CPACK_PACKAGE_NAME stencilref)
set(CPACK_PACKAGE_VENDOR stencilref)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
# Each package's description: its first line is the package's summary (Debian policy).
string(CONCAT CPACK_COMPONENT_RUNTIME_DESCRIPTION
    "Pixel-exact checks of stencil-buffer planar mirrors and shadows against a ray tracer\n"
    "stencilref renders each scene with the stencil technique (OpenGL 3.3 on OSMesa) and with\n"
    "an exact Embree ray tracer, compares the two pixel by pixel and names the artifact class\n"
    "of every difference. `stencilref validate --bundled` runs the bundled suite.")
string(CONCAT CPACK_COMPONENT_DEVELOPMENT_DESCRIPTION
    "stencilref's libraries, headers, CMake package and pkg-config file\n"
    "The libraries of stencilref (scenes, both renderers, the comparison and its\n"
    "diagnosis, the suite) for use from another project: find_package(stencilref CONFIG), and\n"
    "stencilref::testing, a GoogleTest assertion that prints the diagnosis.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_GENERATOR DEB)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL Runtime Development)

set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "stencilref maintainers")
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)

set(CPACK_DEBIAN_RUNTIME_PACKAGE_NAME stencilref)
set(CPACK_DEBIAN_RUNTIME_PACKAGE_SHLIBDEPS ON)
# libOSMesa is opened with dlopen when a GL context is made (raster/osmesa_library.cpp), so
# dpkg-shlibdeps cannot see it: named here, merged with what it computes.
set(CPACK_DEBIAN_RUNTIME_PACKAGE_DEPENDS "libosmesa6 (>= 22.3)")

set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_NAME libstencilref-dev)
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SECTION libdevel)
# What the package config's find_dependency calls find: the public dependencies (fmt, glm,
# OSMesa through pkg-config) and, for static archives, the libraries' private ones.
set(_stencilref_dev_depends
    "stencilref (= ${PROJECT_VERSION})" libfmt-dev libglm-dev libosmesa6-dev pkg-config)
if(NOT STENCILREF_SHARED)
    list(APPEND _stencilref_dev_depends nlohmann-json3-dev libtinyobjloader-dev libtinygltf-dev
         libopenimageio-dev libopenexr-dev libpng-dev libembree-dev libtbb-dev)
endif()
list(JOIN _stencilref_dev_depends ", " CPACK_DEBIAN_DEVELOPMENT_PACKAGE_DEPENDS)
# stencilref::testing (testing/testing.h) needs GoogleTest.
set(CPACK_DEBIAN_DEVELOPMENT_PACKAGE_SUGGESTS libgtest-dev)

include(CPack)
