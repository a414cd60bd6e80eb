# cmake -DOUTPUT=<header> "-DINPUTS=<a.glsl>;<b.glsl>" -P embed_shaders.cmake
#
# Writes a C++ header that holds each GLSL file as a raw string literal, so that the shaders can
# be edited as .glsl files and still be part of the library (no file to find at run time).
# surface.vert.glsl becomes `inline constexpr const char* kSurfaceVert` in
# namespace stencilref::raster::detail. The constants the C++ code injects (MAX_LIGHTS, ...) are
# not expanded here: raster/shaders.cpp inserts them after the #version line.
if(NOT OUTPUT OR NOT INPUTS)
    message(FATAL_ERROR "usage: cmake -DOUTPUT=<header> -DINPUTS=<files> -P embed_shaders.cmake")
endif()

set(text "// Generated from raster/shaders/*.glsl by raster/embed_shaders.cmake: do not edit.\n")
string(APPEND text "#pragma once\n\nnamespace stencilref::raster::detail {\n\n")
foreach(input IN LISTS INPUTS)
    get_filename_component(file "${input}" NAME)
    string(REGEX REPLACE "\\.glsl$" "" stem "${file}")
    string(REGEX REPLACE "[._]" ";" parts "${stem}")
    set(identifier "k")
    foreach(part IN LISTS parts)
        string(SUBSTRING "${part}" 0 1 first)
        string(TOUPPER "${first}" first)
        string(SUBSTRING "${part}" 1 -1 rest)
        string(APPEND identifier "${first}${rest}")
    endforeach()
    file(READ "${input}" source)
    if(source MATCHES "\\)glsl\"")
        message(FATAL_ERROR "${input} contains )glsl\", the end of the raw string literal")
    endif()
    string(APPEND text "/// raster/shaders/${file}\n")
    string(APPEND text "inline constexpr const char* ${identifier} = R\"glsl(${source})glsl\";\n\n")
endforeach()
string(APPEND text "}  // namespace stencilref::raster::detail\n")

# Rewritten only when it changes, so that an unchanged shader recompiles nothing.
file(WRITE "${OUTPUT}.tmp" "${text}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
