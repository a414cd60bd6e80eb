# core: what every module shares — the Image type and its I/O, the Error type, the AOV contract.
add_library(stencilref_core
    aov.cpp
    atomic_file.cpp
    error.cpp
    image.cpp
    suggest.cpp
    threads.cpp
)
add_library(stencilref::core ALIAS stencilref_core)
target_include_directories(stencilref_core PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_compile_definitions(stencilref_core PRIVATE STENCILREF_VERSION="${STENCILREF_VERSION_STRING}")
target_link_libraries(stencilref_core
    PUBLIC fmt::fmt glm::glm
    PRIVATE OpenImageIO::OpenImageIO OpenEXR::OpenEXR TBB::tbb stencilref::warnings)
