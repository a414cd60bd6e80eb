# raster: the stencil rasterizer on OSMesa (OpenGL 3.3 core; llvmpipe or softpipe).
add_library(stencilref_raster
    depth_stencil.cpp
    gl_context.cpp
    rasterizer.cpp
)
add_library(stencilref::raster ALIAS stencilref_raster)
target_link_libraries(stencilref_raster
    PUBLIC stencilref::scenes stencilref::core PkgConfig::OSMESA
    PRIVATE stencilref::warnings)
