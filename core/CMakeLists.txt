# core: what every module shares — the Image type and its I/O, the Error type, the AOV contract.
add_library(stencilref_core
    aov.cpp
    atomic_file.cpp
    deadline.cpp
    error.cpp
    exr_attributes.cpp
    exr_file.cpp
    image.cpp
    json.cpp
    oiio_plugin.cpp
    png_file.cpp
    suggest.cpp
    threads.cpp
    tool.cpp
)
add_library(stencilref::core ALIAS stencilref_core)
target_include_directories(stencilref_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)

# The OpenImageIO plugin (core/detail/oiio_plugin.h): a module loaded with dlopen by the commands
# that need OpenImageIO. It is looked for at STENCILREF_PLUGIN_RELATIVE_DIR from the running
# executable's folder: the same place in the build tree (beside cli/) and in an install
# (<prefix>/<libdir>/stencilref beside <prefix>/bin), then in the install folder itself.
include(GNUInstallDirs)
set(STENCILREF_PLUGIN_INSTALL_DIR "${CMAKE_INSTALL_LIBDIR}/stencilref")
file(RELATIVE_PATH STENCILREF_PLUGIN_RELATIVE_DIR "${CMAKE_INSTALL_FULL_BINDIR}"
     "${CMAKE_INSTALL_FULL_LIBDIR}/stencilref")
cmake_path(SET STENCILREF_PLUGIN_BUILD_DIR NORMALIZE
           "${PROJECT_BINARY_DIR}/cli/${STENCILREF_PLUGIN_RELATIVE_DIR}")
# For the install rules (the plugin goes to STENCILREF_PLUGIN_INSTALL_DIR) and the tests (which
# run from tests/ and name the build's folder in STENCILREF_PLUGIN_DIR).
set(STENCILREF_PLUGIN_INSTALL_DIR "${STENCILREF_PLUGIN_INSTALL_DIR}" PARENT_SCOPE)
set(STENCILREF_PLUGIN_BUILD_DIR "${STENCILREF_PLUGIN_BUILD_DIR}" PARENT_SCOPE)

add_library(stencilref_oiio MODULE
    oiio_module.cpp
    quiet_stderr.cpp
)
set_target_properties(stencilref_oiio PROPERTIES
    PREFIX ""
    LIBRARY_OUTPUT_DIRECTORY "${STENCILREF_PLUGIN_BUILD_DIR}"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(stencilref_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(stencilref_oiio PRIVATE OpenImageIO::OpenImageIO stencilref::warnings)

target_compile_definitions(stencilref_core PRIVATE
    STENCILREF_VERSION="${STENCILREF_VERSION_STRING}"
    STENCILREF_PLUGIN_RELATIVE_DIR="${STENCILREF_PLUGIN_RELATIVE_DIR}"
    STENCILREF_PLUGIN_INSTALL_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/stencilref")
target_link_libraries(stencilref_core
    PUBLIC fmt::fmt glm::glm nlohmann_json::nlohmann_json
    PRIVATE OpenEXR::OpenEXR PNG::PNG TBB::tbb ${CMAKE_DL_LIBS} stencilref::warnings)
# Whatever links core may load the plugin: build it with core.
add_dependencies(stencilref_core stencilref_oiio)
