# raster: the stencil rasterizer on OSMesa (OpenGL 3.3 core; llvmpipe or softpipe).

# The GLSL sources, embedded at build time as raw string literals (raster/embed_shaders.cmake).
set(STENCILREF_RASTER_SHADERS
    ${CMAKE_CURRENT_SOURCE_DIR}/shaders/surface.vert.glsl
    ${CMAKE_CURRENT_SOURCE_DIR}/shaders/surface.frag.glsl
)
set(STENCILREF_RASTER_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/include)
add_custom_command(
    OUTPUT ${STENCILREF_RASTER_GENERATED}/raster/generated/shaders.h
    COMMAND ${CMAKE_COMMAND}
            -DOUTPUT=${STENCILREF_RASTER_GENERATED}/raster/generated/shaders.h
            "-DINPUTS=${STENCILREF_RASTER_SHADERS}"
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
    DEPENDS ${STENCILREF_RASTER_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
    COMMENT "Embedding the rasterizer's GLSL shaders"
    VERBATIM)

add_library(stencilref_raster
    bench.cpp
    depth_stencil.cpp
    gl.cpp
    gl_forwarders.cpp
    gpu_scene.cpp
    osmesa_library.cpp
    pass_dump.cpp
    passes.cpp
    protections.cpp
    raster.cpp
    render_state.cpp
    shaders.cpp
    ${STENCILREF_RASTER_GENERATED}/raster/generated/shaders.h
)
add_library(stencilref::raster ALIAS stencilref_raster)
target_include_directories(stencilref_raster PRIVATE ${STENCILREF_RASTER_GENERATED})
# OSMesa's headers only: the library is loaded when the first context is made
# (raster/detail/osmesa_library.h), so no executable links it and only rendering pays for it.
target_include_directories(stencilref_raster
    PUBLIC $<TARGET_PROPERTY:PkgConfig::OSMESA,INTERFACE_INCLUDE_DIRECTORIES>)
target_link_libraries(stencilref_raster
    PUBLIC stencilref::scenes stencilref::core
    PRIVATE ${CMAKE_DL_LIBS} stencilref::warnings)
