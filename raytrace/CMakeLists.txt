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
    PRIVATE embree TBB::tbb OpenImageIO::OpenImageIO stencilref::warnings)
# The tile loops (render.cpp, bench.cpp) are this project's hot code: -O3 vectorises their
# per-tile plane loops.
# Measured with `stencilref bench trace` against the preset's -O2: the renderer's frame ~10 %
# faster, the bare loop ~6 %, the ratio ours/bare up by about 0.04 (docs/architecture.md).
# -ffp-contract=off: the float and SIMD instantiations of the shading formula must round alike,
# so no multiply and add may fuse into an FMA.
target_compile_options(stencilref_raytrace PRIVATE $<$<CONFIG:Release,RelWithDebInfo>:-O3>
                                                   -ffp-contract=off)
