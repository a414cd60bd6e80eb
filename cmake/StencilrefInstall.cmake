# Installing stencilref (docs/install.md): the executable, the libraries with their public
# headers and a CMake package (find_package(stencilref CONFIG)), a pkg-config file, the bundled
# scenes, meshes, textures and goldens, and the docs; then a Debian package through CPack
# (cmake/StencilrefPackage.cmake). Included once from the root CMakeLists.txt, after every module.
#
# Layout under the prefix (GNUInstallDirs):
#   bin/stencilref
#   include/stencilref/<module>/<header>.h   the in-tree layout: #include "compare/compare.h"
#   lib/libstencilref_<module>.a            (or .so with BUILD_SHARED_LIBS=ON)
#   lib/cmake/stencilref/                   the package: config, version, targets
#   lib/pkgconfig/stencilref.pc
#   share/stencilref/scenes/                the bundled scenes, meshes/, textures/, goldens/
#   share/doc/stencilref/                   README.md and docs/
# Components: Runtime (what the executable needs: itself, share/stencilref, the docs) and
# Development (headers, libraries, the CMake and pkg-config files).

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(STENCILREF_INSTALL_INCLUDEDIR "${CMAKE_INSTALL_INCLUDEDIR}/stencilref")
set(STENCILREF_INSTALL_DATADIR "${CMAKE_INSTALL_DATADIR}/stencilref")
set(STENCILREF_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/stencilref")

# The libraries a consumer links, each exported as stencilref::<name without the prefix>. To
# install another library, add its target here (and its public headers below).
set(STENCILREF_INSTALLED_LIBRARIES
    stencilref_core
    stencilref_scenes
    stencilref_raytrace
    stencilref_raster
    stencilref_compare
    stencilref_validate_report
    stencilref_validate
)
# Executables installed to bin/ (Runtime). Plugins the executable loads at run time belong in
# the Runtime component too: install(TARGETS <plugin> LIBRARY DESTINATION ... COMPONENT Runtime).
set(STENCILREF_INSTALLED_PROGRAMS stencilref)

# stencilref_public_headers(<target> <folder> <header>...): the headers of <folder>/ that a
# consumer includes, installed as include/stencilref/<folder>/<header>. The tables of
# docs/architecture.md; detail/ headers stay private.
function(stencilref_public_headers target folder)
    list(TRANSFORM ARGN PREPEND "${PROJECT_SOURCE_DIR}/${folder}/")
    target_sources(${target} PUBLIC FILE_SET HEADERS BASE_DIRS "${PROJECT_SOURCE_DIR}" FILES ${ARGN})
endfunction()
stencilref_public_headers(stencilref_core core
    aov.h atomic_file.h deadline.h error.h image.h suggest.h threads.h)
stencilref_public_headers(stencilref_scenes scenes
    limits.h matrices.h meshes.h scenes.h shading.h texture.h)
stencilref_public_headers(stencilref_raytrace raytrace raytrace.h bench.h)
stencilref_public_headers(stencilref_raster raster raster.h bench.h)
stencilref_public_headers(stencilref_compare compare compare.h)
stencilref_public_headers(stencilref_validate_report validate report.h)
stencilref_public_headers(stencilref_validate validate
    validate.h expectations.h reproduce.h selection.h)

# Static archives take their private dependencies along as link-only entries of the exported
# targets, so the warnings target is exported too (it adds nothing to a consumer's link).
set(_stencilref_exported ${STENCILREF_INSTALLED_LIBRARIES} stencilref_warnings)
foreach(target IN LISTS _stencilref_exported)
    string(REGEX REPLACE "^stencilref_" "" name "${target}")
    set_target_properties(${target} PROPERTIES EXPORT_NAME ${name})
endforeach()

# A shared build: the installed executable finds the libraries beside its bin/ folder.
get_target_property(_stencilref_core_type stencilref_core TYPE)
if(_stencilref_core_type STREQUAL "SHARED_LIBRARY")
    set(STENCILREF_SHARED ON)
    file(RELATIVE_PATH _stencilref_bin_to_lib "/prefix/${CMAKE_INSTALL_BINDIR}"
         "/prefix/${CMAKE_INSTALL_LIBDIR}")
    set_target_properties(${STENCILREF_INSTALLED_PROGRAMS} PROPERTIES
        INSTALL_RPATH "$ORIGIN/${_stencilref_bin_to_lib}")
    foreach(target IN LISTS STENCILREF_INSTALLED_LIBRARIES)
        set_target_properties(${target} PROPERTIES VERSION ${PROJECT_VERSION}
                                                   SOVERSION ${PROJECT_VERSION_MAJOR})
    endforeach()
else()
    set(STENCILREF_SHARED OFF)
endif()

install(TARGETS ${STENCILREF_INSTALLED_PROGRAMS}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)
# The OpenImageIO plugin that core loads on demand (core/CMakeLists.txt): where the executable
# looks for it, relative to bin/.
install(TARGETS stencilref_oiio
    LIBRARY DESTINATION ${STENCILREF_PLUGIN_INSTALL_DIR} COMPONENT Runtime)
install(TARGETS ${_stencilref_exported}
    EXPORT stencilrefTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Development
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT Runtime
            NAMELINK_COMPONENT Development
    FILE_SET HEADERS DESTINATION ${STENCILREF_INSTALL_INCLUDEDIR} COMPONENT Development)
# `cmake --install --strip` (and the .deb) strips executables and shared libraries; static
# archives keep their symbols but lose their debug information, which names the build folder.
if(NOT STENCILREF_SHARED AND CMAKE_STRIP)
    foreach(target IN LISTS STENCILREF_INSTALLED_LIBRARIES)
        install(CODE "
            if(CMAKE_INSTALL_DO_STRIP)
                execute_process(COMMAND \"${CMAKE_STRIP}\" --strip-debug --enable-deterministic-archives
                    \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_LIBDIR}/$<TARGET_FILE_NAME:${target}>\"
                    COMMAND_ERROR_IS_FATAL ANY)
            endif()"
            COMPONENT Development)
    endforeach()
endif()
install(EXPORT stencilrefTargets
    NAMESPACE stencilref::
    DESTINATION ${STENCILREF_INSTALL_CMAKEDIR}
    COMPONENT Development)

# The GoogleTest entry point (testing/testing.h), exported on its own so that the package needs
# GoogleTest only where a consumer asks for stencilref::testing.
if(TARGET stencilref_testing)
    set_target_properties(stencilref_testing PROPERTIES EXPORT_NAME testing)
    install(TARGETS stencilref_testing
        EXPORT stencilrefTestingTargets
        FILE_SET HEADERS DESTINATION ${STENCILREF_INSTALL_INCLUDEDIR} COMPONENT Development)
    install(EXPORT stencilrefTestingTargets
        NAMESPACE stencilref::
        DESTINATION ${STENCILREF_INSTALL_CMAKEDIR}
        COMPONENT Development)
endif()

configure_package_config_file(
    "${PROJECT_SOURCE_DIR}/cmake/stencilrefConfig.cmake.in"
    "${PROJECT_BINARY_DIR}/cmake/stencilrefConfig.cmake"
    INSTALL_DESTINATION ${STENCILREF_INSTALL_CMAKEDIR}
    PATH_VARS STENCILREF_INSTALL_DATADIR)
write_basic_package_version_file(
    "${PROJECT_BINARY_DIR}/cmake/stencilrefConfigVersion.cmake"
    VERSION ${PROJECT_VERSION}
    COMPATIBILITY SameMajorVersion)
install(FILES "${PROJECT_BINARY_DIR}/cmake/stencilrefConfig.cmake"
              "${PROJECT_BINARY_DIR}/cmake/stencilrefConfigVersion.cmake"
    DESTINATION ${STENCILREF_INSTALL_CMAKEDIR}
    COMPONENT Development)

# pkg-config: relocatable (the prefix is found from the .pc file's own folder). Static archives
# need their dependencies on every link, shared libraries only on their own.
file(RELATIVE_PATH STENCILREF_PC_TO_PREFIX "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
string(REGEX REPLACE "/$" "" STENCILREF_PC_TO_PREFIX "${STENCILREF_PC_TO_PREFIX}")
set(STENCILREF_PC_LIBS "")
foreach(target IN ITEMS stencilref_validate stencilref_validate_report stencilref_raster
                        stencilref_raytrace stencilref_compare stencilref_scenes stencilref_core)
    string(APPEND STENCILREF_PC_LIBS " -l${target}")
endforeach()
if(STENCILREF_SHARED)
    set(STENCILREF_PC_REQUIRES "fmt glm osmesa")
    set(STENCILREF_PC_REQUIRES_PRIVATE "OpenImageIO OpenEXR libpng tbb tinyobjloader tinygltf")
    set(STENCILREF_PC_LIBS_PRIVATE "-lembree3 -ldl")
else()
    set(STENCILREF_PC_REQUIRES
        "fmt glm osmesa OpenImageIO OpenEXR libpng tbb tinyobjloader tinygltf")
    set(STENCILREF_PC_REQUIRES_PRIVATE "")
    string(APPEND STENCILREF_PC_LIBS " -lembree3 -ldl")
    set(STENCILREF_PC_LIBS_PRIVATE "")
endif()
configure_file("${PROJECT_SOURCE_DIR}/cmake/stencilref.pc.in"
               "${PROJECT_BINARY_DIR}/cmake/stencilref.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/cmake/stencilref.pc"
    DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig
    COMPONENT Development)

# The bundled scenes with their meshes, textures and goldens: what `validate scenes` runs, and
# `stencilref validate --bundled` finds them at <bin>/../share/stencilref/scenes.
install(DIRECTORY "${PROJECT_SOURCE_DIR}/scenes/"
    DESTINATION ${STENCILREF_INSTALL_DATADIR}/scenes
    COMPONENT Runtime
    FILES_MATCHING
    PATTERN "*.json"
    PATTERN "*.obj"
    PATTERN "*.png"
    PATTERN "*.exr"
    PATTERN "README.md")
install(FILES "${PROJECT_SOURCE_DIR}/README.md"
    DESTINATION ${CMAKE_INSTALL_DOCDIR}
    COMPONENT Runtime)
install(DIRECTORY "${PROJECT_SOURCE_DIR}/docs/"
    DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs
    COMPONENT Runtime)

# The executable looks for its data at one path relative to its own folder, the same when
# installed and in the build tree: there a link to the source tree's scenes stands where the
# installed copy would.
file(RELATIVE_PATH STENCILREF_BIN_TO_DATA "/prefix/${CMAKE_INSTALL_BINDIR}"
     "/prefix/${STENCILREF_INSTALL_DATADIR}")
target_compile_definitions(stencilref PRIVATE
    STENCILREF_BIN_TO_DATA="${STENCILREF_BIN_TO_DATA}")
get_target_property(_stencilref_exe_dir stencilref RUNTIME_OUTPUT_DIRECTORY)
if(NOT _stencilref_exe_dir)
    get_target_property(_stencilref_exe_dir stencilref BINARY_DIR)
endif()
cmake_path(ABSOLUTE_PATH STENCILREF_BIN_TO_DATA BASE_DIRECTORY "${_stencilref_exe_dir}"
           NORMALIZE OUTPUT_VARIABLE _stencilref_build_data)
file(MAKE_DIRECTORY "${_stencilref_build_data}")
file(CREATE_LINK "${PROJECT_SOURCE_DIR}/scenes" "${_stencilref_build_data}/scenes" SYMBOLIC)

include("${CMAKE_CURRENT_LIST_DIR}/StencilrefPackage.cmake")
