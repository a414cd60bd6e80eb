// RasterConfig::subpixelBits: the vertex shader rounds window positions to 1/2^bits pixel, so a
// quad's edges land where GL's coverage rules put the rounded edges. The quad's edges lie at
// window x = 10.56 and 20.56 (pixel centres are at half-integers): unrounded, columns 11..20
// are covered; rounded to 1/8 pixel or coarser both edges fall on the centres 10.5 and 20.5,
// and the top-left rule (a centre on a left edge is in, on a right edge out) covers 10..19.

#include <string>

#include <gtest/gtest.h>

#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"
#include "raster/raster.h"
#include "scenes/scenes.h"

namespace stencilref::raster {
namespace {

/// A 64 × 64 view, fov 90°, of a quad 10 units ahead: window x = 32 · (1 − X / 10), since the
/// view's right is −X (looking along +Z with +Y up). X = 6.7 gives 10.56, X = 3.575 gives 20.56.
const char* kScene = R"({
  "format": 1,
  "camera": {"eye": [0, 0, -10], "target": [0, 0, 0], "up": [0, 1, 0], "fov_y_deg": 90,
             "width": 64, "height": 64},
  "ambient": [1, 1, 1],
  "lights": [],
  "materials": {"white": {"albedo": [1, 1, 1]}},
  "objects": [
    {"name": "quad", "mesh": {"type": "quad", "size": [3.125, 4]}, "material": "white",
     "transform": {"rotate_deg": [0, 180, 0], "translate": [5.1375, 0, 0]}}
  ]
})";

/// The columns of row 32 the quad covers (objectId 1), as "first..last".
std::string coveredColumns(int bits) {
    const scenes::Scene scene = scenes::parseScene(kScene, "subpixel.json");
    RasterConfig config;
    config.subpixelBits = bits;
    const Image image = rasterize(scene, config);
    const std::size_t id = *image.findChannel(aov::kObjectId);
    int first = -1, last = -1;
    for (int x = 0; x < image.width(); ++x)
        if (image.at(id, x, 32) == 1.0f) {
            if (first < 0) first = x;
            last = x;
        }
    return std::to_string(first) + ".." + std::to_string(last);
}

TEST(SubpixelBits, UnroundedAndFineGridsKeepTheEdgesOffTheCentres) {
    EXPECT_EQ(coveredColumns(0), "11..20");  // llvmpipe's own 8 bits: 10.5586, 20.5586
    EXPECT_EQ(coveredColumns(8), "11..20");
    EXPECT_EQ(coveredColumns(4), "11..20");  // 169/16 = 10.5625, 329/16 = 20.5625
}

TEST(SubpixelBits, CoarseGridsMoveTheEdgesOntoThePixelCentres) {
    for (const int bits : {1, 2, 3}) {
        SCOPED_TRACE(bits);
        EXPECT_EQ(coveredColumns(bits), "10..19");
    }
}

TEST(SubpixelBits, TheMetadataRecordsTheBitsSnappedToAndNothingWithoutSnapping) {
    const scenes::Scene scene = scenes::parseScene(kScene, "subpixel.json");
    RasterConfig config;
    for (const int bits : {1, 4, 8}) {
        config.subpixelBits = bits;
        EXPECT_EQ(rasterize(scene, config).metadata().at(aov::kMetaSubpixelBits),
                  std::to_string(bits));
    }
    config.subpixelBits = 0;  // the driver's own precision: nothing declared
    EXPECT_FALSE(rasterize(scene, config).metadata().contains(aov::kMetaSubpixelBits));
}

TEST(SubpixelBits, OutOfRangeIsRefused) {
    const scenes::Scene scene = scenes::parseScene(kScene, "subpixel.json");
    RasterConfig config;
    config.subpixelBits = kMaxSubpixelBits + 1;
    EXPECT_THROW(rasterize(scene, config), Error);
    config.subpixelBits = -1;
    EXPECT_THROW(rasterize(scene, config), Error);
}

}  // namespace
}  // namespace stencilref::raster
