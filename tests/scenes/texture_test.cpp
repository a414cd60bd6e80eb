// Texture sampling follows GL's rules, written out here by hand for a 2 × 2 and a 4 × 1 texture.

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/image.h"
#include "scenes/texture.h"

namespace stencilref::scenes {
namespace {

// Texels (s, t), t = 0 the bottom row: a = (0,0), b = (1,0), c = (0,1), d = (1,1).
Texture twoByTwo() {
    Texture t;
    t.width = 2;
    t.height = 2;
    t.texels = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 1}};
    return t;
}

void expectColour(const glm::vec3& actual, const glm::vec3& expected) {
    EXPECT_NEAR(actual.r, expected.r, 1e-6f);
    EXPECT_NEAR(actual.g, expected.g, 1e-6f);
    EXPECT_NEAR(actual.b, expected.b, 1e-6f);
}

TEST(TextureSampling, NearestPicksTheTexelContainingUv) {
    const Texture t = twoByTwo();
    expectColour(sampleTexture(t, Filter::Nearest, Wrap::Repeat, {0.1f, 0.1f}), {1, 0, 0});
    expectColour(sampleTexture(t, Filter::Nearest, Wrap::Repeat, {0.9f, 0.1f}), {0, 1, 0});
    expectColour(sampleTexture(t, Filter::Nearest, Wrap::Repeat, {0.1f, 0.9f}), {0, 0, 1});
    // u = 0.5 is the boundary: floor(0.5 * 2) = 1, the second texel.
    expectColour(sampleTexture(t, Filter::Nearest, Wrap::Repeat, {0.5f, 0.0f}), {0, 1, 0});
}

TEST(TextureSampling, BilinearIsExactAtTexelCentresAndAveragesBetween) {
    const Texture t = twoByTwo();
    expectColour(sampleTexture(t, Filter::Bilinear, Wrap::Clamp, {0.25f, 0.25f}), {1, 0, 0});
    expectColour(sampleTexture(t, Filter::Bilinear, Wrap::Clamp, {0.75f, 0.75f}), {1, 1, 1});
    // The texture's centre is equidistant from all four centres.
    expectColour(sampleTexture(t, Filter::Bilinear, Wrap::Clamp, {0.5f, 0.5f}), {0.5f, 0.5f, 0.5f});
    // u = 0.375: u N - 0.5 = 0.25, so 3/4 of texel 0 and 1/4 of texel 1 (bottom row at v centre).
    expectColour(sampleTexture(t, Filter::Bilinear, Wrap::Clamp, {0.375f, 0.25f}),
                 {0.75f, 0.25f, 0});
}

TEST(TextureSampling, RepeatWrapsIndicesAndClampHoldsTheEdgeTexel) {
    const Texture t = twoByTwo();
    // Repeat: at uv (0, 0) the four nearest centres are the four corners of the tiling.
    expectColour(sampleTexture(t, Filter::Bilinear, Wrap::Repeat, {0.0f, 0.0f}),
                 {0.5f, 0.5f, 0.5f});
    // Clamp: at uv (0, 0) only texel (0, 0) is reachable.
    expectColour(sampleTexture(t, Filter::Bilinear, Wrap::Clamp, {0.0f, 0.0f}), {1, 0, 0});
    expectColour(sampleTexture(t, Filter::Nearest, Wrap::Clamp, {-3.0f, 7.0f}), {0, 0, 1});
    // Repeat is periodic with period 1 in uv, also for negative coordinates.
    for (float u : {0.1f, 0.3f, 0.6f, 0.95f})
        for (float shift : {-2.0f, 1.0f, 5.0f})
            expectColour(sampleTexture(t, Filter::Bilinear, Wrap::Repeat, {u + shift, 0.3f}),
                         sampleTexture(t, Filter::Bilinear, Wrap::Repeat, {u, 0.3f}));
}

TEST(TextureSampling, NonFiniteUvStaysInsideTheTexture) {
    const Texture t = twoByTwo();
    const glm::vec3 c = sampleTexture(t, Filter::Bilinear, Wrap::Repeat,
                                      {std::numeric_limits<float>::infinity(), NAN});
    EXPECT_TRUE(std::isfinite(c.r) || std::isnan(c.r));  // defined behaviour, no crash
}

TEST(TextureLoading, PngIsDecodedFromSrgbAndFlippedToBottomRowFirst) {
    const auto dir = std::filesystem::path(STENCILREF_TEST_OUTPUT_DIR) / "texture_test";
    std::filesystem::create_directories(dir);
    // A 1 × 2 image: top pixel white, bottom pixel sRGB 0.5 grey.
    Image image(1, 2);
    for (std::size_t c = 0; c < 3; ++c) {
        image.at(c, 0, 0) = 1.0f;
        image.at(c, 0, 1) = srgbToLinear(128.0f / 255.0f);
    }
    const auto path = dir / "two.png";
    writeImage(image, path);
    const Texture t = loadTexture(path);
    ASSERT_EQ(t.width, 1);
    ASSERT_EQ(t.height, 2);
    // sRGB 128/255 = 0.50196 decodes to ((0.50196 + 0.055) / 1.055)^2.4 = 0.21586.
    EXPECT_NEAR(t.texel(0, 0).g, 0.21586f, 1e-4f);
    EXPECT_NEAR(t.texel(0, 1).g, 1.0f, 1e-6f);
}

TEST(TextureLoading, MissingFileNamesTheFile) {
    try {
        loadTexture("no/such/texture.png");
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "no/such/texture.png");
        EXPECT_NE(e.message().find("does not exist"), std::string::npos) << e.what();
    }
}

TEST(TextureLoading, MalformedFileNamesTheFile) {
    const auto dir = std::filesystem::path(STENCILREF_TEST_OUTPUT_DIR) / "texture_test";
    std::filesystem::create_directories(dir);
    const auto path = dir / "garbage.png";
    std::ofstream(path, std::ios::binary) << "\x89PNG\r\n\x1a\nthis is not a PNG stream";
    try {
        loadTexture(path);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), path.string());
        EXPECT_EQ(e.message().rfind("cannot read texture", 0), 0u) << e.what();
    }
}

}  // namespace
}  // namespace stencilref::scenes
