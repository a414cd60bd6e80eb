# raytrace: the Embree ground-truth renderer (see raytrace/raytrace.h and docs/architecture.md).
add_library(stencilref_raytrace
    embree.cpp
    render.cpp
)
add_library(stencilref::raytrace ALIAS stencilref_raytrace)
target_link_libraries(stencilref_raytrace
    PUBLIC stencilref::scenes stencilref::core
    PRIVATE embree TBB::tbb stencilref::warnings)
