// stencilref::testing::matches(): the verdict as an AssertionResult and its failure message,
// on images whose differences are made here (counts by construction) and on a bundled scene
// whose expect block says which class an unmasked mirror shows (scenes/mirror-and-shadow.json).

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include "raster/raster.h"
#include "raytrace/raytrace.h"
#include "scenes/scenes.h"
#include "testing/testing.h"

namespace stencilref {
namespace {

using ::testing::AssertionResult;

/// A 16 × 8 image of a smooth, asymmetric pattern (linear colour), no AOVs.
Image pattern() {
    Image image(16, 8);
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            image.at(0, x, y) = 0.2f + 0.04f * float(x);
            image.at(1, x, y) = 0.3f + 0.05f * float(y);
            image.at(2, x, y) = 0.5f + 0.3f * std::sin(0.5f * float(x + 2 * y));
        }
    return image;
}

bool contains(const AssertionResult& r, const std::string& text) {
    return std::string(r.message()).find(text) != std::string::npos;
}

TEST(Matches, AnImageMatchesItself) {
    const Image image = pattern();
    EXPECT_TRUE(testing::matches(image, image));
}

TEST(Matches, AFailureCountsTheFailingPixels) {
    const Image reference = pattern();
    Image test = reference;
    // Three pixels black: far beyond 3/255 in sRGB.
    for (int x : {2, 7, 11})
        for (std::size_t c = 0; c < 3; ++c) test.at(c, x, 5) = 0.0f;
    const AssertionResult r = testing::matches(reference, test);
    EXPECT_FALSE(r);
    EXPECT_TRUE(contains(r, "fail: ")) << r.message();
    EXPECT_TRUE(contains(r, "3 of 128 pixels fail (over 3/255)")) << r.message();
    EXPECT_TRUE(contains(r, "no diagnosis")) << r.message();
}

TEST(Matches, AFlippedImageGetsTheHint) {
    const Image reference = pattern();
    Image test = reference;
    for (int y = 0; y < test.height(); ++y)
        for (int x = 0; x < test.width(); ++x)
            for (std::size_t c = 0; c < 3; ++c)
                test.at(c, x, y) = reference.at(c, x, reference.height() - 1 - y);
    const AssertionResult r = testing::matches(reference, test);
    EXPECT_FALSE(r);
    EXPECT_TRUE(contains(r, "hint: ") && contains(r, "flipped vertically")) << r.message();
}

TEST(Matches, ImagesThatCannotBeComparedFailWithTheErrorInsteadOfThrowing) {
    const AssertionResult r = testing::matches(pattern(), Image(8, 8));
    EXPECT_FALSE(r);
    EXPECT_TRUE(contains(r, "stencilref: error: ")) << r.message();
    const AssertionResult missing =
        testing::matches(std::filesystem::path("no-such-reference.exr"), "no-such-test.png");
    EXPECT_FALSE(missing);
    EXPECT_TRUE(contains(missing, "no-such-reference.exr")) << missing.message();
}

/// The one-level reference with the AOVs the diagnosis reads, as `validate` traces it.
Image reference(const scenes::Scene& scene) {
    raytrace::TraceConfig config;
    config.maxDepth = 1;
    config.layers = true;
    config.virtualImages = true;
    return raytrace::trace(scene, config);
}

TEST(Matches, TheStencilImageMatchesAndAnUnmaskedMirrorFailsNamingTheLeakAndItsBox) {
    const scenes::Scene scene =
        scenes::loadScene(STENCILREF_SOURCE_DIR "/scenes/mirror-and-shadow.json");
    const Image ref = reference(scene);
    raster::Rasterizer rasterizer(scene);
    EXPECT_TRUE(testing::matches(ref, rasterizer.render({})));

    raster::RasterConfig unmasked;
    unmasked.protections.mirrorStencil = false;
    const Image leaking = rasterizer.render(unmasked);
    const AssertionResult r = testing::matches(ref, leaking);
    EXPECT_FALSE(r);
    // The box printed is the one around the leak's pixels in the class map.
    compare::CompareConfig config;
    config.keepClassMap = true;
    const compare::CompareResult result = compare::compare(ref, leaking, config);
    int x0 = ref.width(), y0 = ref.height(), x1 = -1, y1 = -1;
    std::size_t pixels = 0;
    for (int y = 0; y < ref.height(); ++y)
        for (int x = 0; x < ref.width(); ++x)
            if (result.classMap[std::size_t(y) * std::size_t(ref.width()) + std::size_t(x)] ==
                compare::ArtifactClass::MirrorLeak) {
                ++pixels;
                x0 = std::min(x0, x), y0 = std::min(y0, y), x1 = std::max(x1, x),
                y1 = std::max(y1, y);
            }
    ASSERT_GT(pixels, 0u);
    const std::string line = "mirror_leak: " + std::to_string(pixels) + " pixels in (" +
                             std::to_string(x0) + ", " + std::to_string(y0) + ")–(" +
                             std::to_string(x1) + ", " + std::to_string(y1) +
                             "), fails the verdict";
    EXPECT_TRUE(contains(r, line)) << line << "\n" << r.message();
    // As a test's author sees it: the failed expectation's output names the class.
    EXPECT_NONFATAL_FAILURE(EXPECT_TRUE(testing::matches(ref, leaking)), "mirror_leak: ");
}

}  // namespace
}  // namespace stencilref
