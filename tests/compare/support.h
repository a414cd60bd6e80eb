#pragma once
// Test support for compare/: synthetic images whose differences are known by construction.
// Values are set in sRGB where the expected errors are stated in 1/255 units, and converted to
// the linear values an Image holds with core's srgbToLinear.

#include <map>
#include <string>

#include "core/aov.h"
#include "core/image.h"

namespace stencilref::testing {

/// A width × height image of one sRGB colour, A = 1.
inline Image srgbImage(int width, int height, float r, float g, float b) {
    return Image(width, height, {srgbToLinear(r), srgbToLinear(g), srgbToLinear(b)});
}

/// Sets pixel (x, y) to an sRGB colour.
inline void setSrgb(Image& image, int x, int y, float r, float g, float b) {
    image.at(0, x, y) = srgbToLinear(r);
    image.at(1, x, y) = srgbToLinear(g);
    image.at(2, x, y) = srgbToLinear(b);
}

/// Sets pixel (x, y) to a linear colour.
inline void setLinear(Image& image, int x, int y, float r, float g, float b) {
    image.at(0, x, y) = r;
    image.at(1, x, y) = g;
    image.at(2, x, y) = b;
}

/// The metadata both renderers write, for a one-sample image of `scene` with shadow `alpha`.
inline std::map<std::string, std::string> renderMetadata(const std::string& renderer,
                                                         const std::string& alpha = "0.5",
                                                         const std::string& hash = "00ff") {
    return {{aov::kMetaRenderer, renderer}, {aov::kMetaSpp, "1"},
            {aov::kMetaOffsets, "0.5,0.5"}, {aov::kMetaMaxDepth, "1"},
            {aov::kMetaLayers, "off"},      {aov::kMetaSceneFile, "scene.json"},
            {aov::kMetaSceneHash, hash},    {aov::kMetaShadowAlpha, alpha}};
}

}  // namespace stencilref::testing
