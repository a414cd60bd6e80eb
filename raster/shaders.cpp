// The embedded GLSL sources with the C++ constants injected (see detail/shaders.h).

#include "raster/detail/shaders.h"

#include <fmt/format.h>

#include "core/error.h"
#include "raster/generated/shaders.h"
#include "raster/raster.h"

namespace stencilref::raster::detail {

std::string injectShaderConstants(std::string_view source) {
    const std::size_t versionEnd = source.find('\n');
    STENCILREF_CHECK(source.starts_with("#version") && versionEnd != std::string_view::npos);
    std::string out(source.substr(0, versionEnd + 1));
    out += fmt::format("#define MAX_LIGHTS {}\n#define DRAW_AOV_COUNT {}\n#line 2\n", kMaxLights,
                       kDrawAovCount);
    out += source.substr(versionEnd + 1);
    return out;
}

std::string surfaceVertexShader() { return injectShaderConstants(kSurfaceVert); }

std::string surfaceFragmentShader() { return injectShaderConstants(kSurfaceFrag); }

}  // namespace stencilref::raster::detail
