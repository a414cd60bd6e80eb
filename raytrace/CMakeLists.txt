# raytrace: the Embree ground-truth renderer (see raytrace/raytrace.h and docs/architecture.md).
add_library(stencilref_raytrace
    bench.cpp
    embree.cpp
    render.cpp
    shade.cpp
)
add_library(stencilref::raytrace ALIAS stencilref_raytrace)
target_link_libraries(stencilref_raytrace
    PUBLIC stencilref::scenes stencilref::core
    PRIVATE embree TBB::tbb $<BUILD_INTERFACE:stencilref::oiio_headers> stencilref::warnings)
# The tile loop is this project's hot code: -O3 vectorises its per-tile plane loops
# (docs/performance.md has the figures). -ffp-contract=off: the float and SIMD instantiations of
# the shading formula must round alike, so no multiply and add may fuse into an FMA.
target_compile_options(stencilref_raytrace PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>
                                                   -ffp-contract=off)
