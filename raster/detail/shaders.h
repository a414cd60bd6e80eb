#pragma once
/// The GLSL sources of raster/shaders/, embedded at build time, with the C++ constants they are
/// sized by injected, so that an array in the shader and the data the C++ code sends it cannot
/// disagree.

#include <string>
#include <string_view>

#include "core/aov.h"

namespace stencilref::raster::detail {

/// The AOVs a draw sets as uniforms (the shader's `uAov[DRAW_AOV_COUNT]`): aov::Aov's Mirror up
/// to ShadowLayers. Z, the last of the shared AOVs, is each fragment's own depth.
inline constexpr int kDrawAovCount = int(aov::Aov::Z);
static_assert(kDrawAovCount + 1 == aov::kSharedAovCount, "Z must be the last shared AOV");

/// `source` with `#define MAX_LIGHTS <kMaxLights>` and `#define DRAW_AOV_COUNT <kDrawAovCount>`
/// inserted after its first line, the #version line that GLSL wants before anything else, and a
/// `#line 2` after them, so that compiler messages count the lines of the .glsl file.
std::string injectShaderConstants(std::string_view source);

/// raster/shaders/surface.vert.glsl, constants injected.
std::string surfaceVertexShader();
/// raster/shaders/surface.frag.glsl, constants injected.
std::string surfaceFragmentShader();

}  // namespace stencilref::raster::detail
