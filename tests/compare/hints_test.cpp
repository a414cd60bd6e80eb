// Hints for engine images and the advisory perceptual metric. Each test image is made from the
// reference by one set-up mistake, computed here from its definition, and the hint must name it.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <gtest/gtest.h>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/image.h"

namespace stencilref::compare {
namespace {

constexpr int kW = 128, kH = 96;

/// A smooth, asymmetric pattern (linear colour) sampled at image point (u, v), in pixels.
std::array<float, 3> pattern(double u, double v) {
    const double a = std::sin(u / 9.0) * std::cos(v / 11.0);
    const double b = std::sin((u + 2.0 * v) / 17.0);
    return {float(0.45 + 0.35 * a), float(0.4 + 0.3 * b), float(0.2 + 0.15 * (u / kW) + 0.1 * a)};
}

/// The pattern at every pixel centre through `map` (pixel centre → pattern point).
template <typename Map>
Image render(Map map) {
    Image im(kW, kH);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const auto [u, v] = map(x + 0.5, y + 0.5);
            const auto c = pattern(u, v);
            for (std::size_t k = 0; k < 3; ++k) im.at(k, x, y) = c[k];
        }
    return im;
}

Image reference() {
    return render([](double u, double v) { return std::pair{u, v}; });
}

/// The first hint, or "" when there is none.
std::string firstHint(const CompareResult& r) { return r.hints.empty() ? "" : r.hints.front(); }

TEST(Hints, AVerticallyFlippedImageIsNamed) {
    const Image ref = reference();
    const Image test = render([](double u, double v) { return std::pair{u, kH - v}; });
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("flipped vertically"), std::string::npos) << firstHint(r);
}

TEST(Hints, LinearValuesStoredAsSrgbAreNamed) {
    const Image ref = reference();
    Image test = ref;  // the engine wrote linear values unencoded; reading decoded them again
    for (std::size_t c = 0; c < 3; ++c)
        for (float& v : test.channel(c)) v = srgbToLinear(v);
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("encoded to sRGB once more"), std::string::npos) << firstHint(r);
}

TEST(Hints, SrgbValuesStoredAsLinearAreNamed) {
    const Image ref = reference();
    Image test = ref;
    for (std::size_t c = 0; c < 3; ++c)
        for (float& v : test.channel(c)) v = linearToSrgb(v);
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("decoded from sRGB once more"), std::string::npos) << firstHint(r);
}

TEST(Hints, AHalfPixelOffsetIsNamed) {
    // Noise differs everywhere when sampled half a pixel off: each test pixel is the mean of a
    // 2 × 2 block of the reference (pixel centres at integer coordinates).
    std::mt19937 random(5);
    std::uniform_real_distribution<float> unit(0.05f, 0.95f);
    Image ref(kW, kH);
    for (std::size_t c = 0; c < 3; ++c)
        for (float& v : ref.channel(c)) v = unit(random);
    Image test = ref;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x)
            for (std::size_t c = 0; c < 3; ++c) {
                const int x1 = std::min(x + 1, kW - 1), y1 = std::min(y + 1, kH - 1);
                test.at(c, x, y) = 0.25f * (ref.at(c, x, y) + ref.at(c, x1, y) + ref.at(c, x, y1) +
                                            ref.at(c, x1, y1));
            }
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("half a pixel (+0.5, +0.5)"), std::string::npos) << firstHint(r);
}

TEST(Hints, AnotherFieldOfViewIsNamedWithItsScale) {
    const Image ref = reference();
    // The test shows everything 1.25 times larger about the centre.
    const Image test = render([](double u, double v) {
        return std::pair{kW / 2.0 + (u - kW / 2.0) / 1.25, kH / 2.0 + (v - kH / 2.0) / 1.25};
    });
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("scaled 1.25× about the centre"), std::string::npos)
        << firstHint(r);
}

TEST(Hints, AnotherAspectRatioIsNamedWithItsStretch) {
    const Image ref = reference();
    // The test shows everything 4/3 times wider (a 4:3 projection in a 16:9 frame, say).
    const Image test = render([](double u, double v) {
        return std::pair{kW / 2.0 + (u - kW / 2.0) * 0.75, v};
    });
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("stretched 1.33× horizontally"), std::string::npos) << firstHint(r);
}

TEST(Hints, NoHintWhenTheImagesNearlyAgree) {
    const Image ref = reference();
    Image test = ref;
    for (int x = 0; x < 20; ++x) test.at(0, x, 3) += 0.2f;
    EXPECT_TRUE(compare(ref, test, {}).hints.empty());
}

TEST(Hints, AHorizontallyFlippedImageIsNamed) {
    const Image ref = reference();
    const Image test = render([](double u, double v) { return std::pair{kW - u, v}; });
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("flipped horizontally"), std::string::npos) << firstHint(r);
}

TEST(Hints, AFlippedImageFailsAsASetUpMismatchFirst) {
    const Image ref = reference();
    const Image test = render([](double u, double v) { return std::pair{u, kH - v}; });
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.status, Status::Fail);
    EXPECT_EQ(r.reason.rfind("set-up mismatch: the test matches far better flipped vertically", 0),
              0u)
        << r.reason;
}

TEST(Hints, TheVerticalFovUsedAsTheHorizontalOneIsNamed) {
    const Image ref = reference();
    // A horizontal fov equal to the scene's vertical one: everything aspect = 4/3 times larger.
    const double aspect = double(kW) / kH;
    const Image test = render([aspect](double u, double v) {
        return std::pair{kW / 2.0 + (u - kW / 2.0) / aspect, kH / 2.0 + (v - kH / 2.0) / aspect};
    });
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("the vertical field of view used as the horizontal one"),
              std::string::npos)
        << firstHint(r);
}

/// A frame lit by a smooth white light: textured (texel values `texel`) on the left two thirds,
/// untextured (albedo 0.5, 0.4, 0.3) on the right. `undecoded` takes each texel's sRGB value for
/// its linear one, as an engine that samples an sRGB texture as linear does.
Image litTexture(bool undecoded) {
    Image im(kW, kH);
    std::mt19937 random(9);
    std::uniform_real_distribution<float> unit(0.05f, 0.9f);
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            const float light = float(0.5 + 0.4 * std::sin(x / 40.0) * std::cos(y / 30.0));
            const std::array<float, 3> tint = {1.0f, 1.0f, 0.95f};
            const std::array<float, 3> albedo = {0.5f, 0.4f, 0.3f};
            const float t = unit(random);  // one grey-green texel per pixel
            const std::array<float, 3> texel = {t * 0.8f, t, t * 0.6f};
            for (std::size_t c = 0; c < 3; ++c) {
                float a = x < 2 * kW / 3 ? texel[c] : albedo[c];
                if (undecoded && x < 2 * kW / 3) a = linearToSrgb(a);
                im.at(c, x, y) = a * light * tint[c];
            }
        }
    return im;
}

TEST(Hints, TexturesNotDecodedFromSrgbAreNamed) {
    const CompareResult r = compare(litTexture(false), litTexture(true), {});
    ASSERT_FALSE(r.hints.empty());
    EXPECT_NE(firstHint(r).find("textures' texels decoded from sRGB"), std::string::npos)
        << firstHint(r);
    for (const std::string& hint : r.hints)  // the whole image's curve does not explain it
        EXPECT_EQ(hint.find("once more"), std::string::npos) << hint;
}

TEST(Hints, SrgbEncodedTwiceIsNotTakenForUndecodedTextures) {
    const Image ref = litTexture(false);
    Image test = ref;
    for (std::size_t c = 0; c < 3; ++c)
        for (float& v : test.channel(c)) v = linearToSrgb(v);
    const CompareResult r = compare(ref, test, {});
    EXPECT_NE(firstHint(r).find("decoded from sRGB once more"), std::string::npos) << firstHint(r);
    for (const std::string& hint : r.hints)
        EXPECT_EQ(hint.find("textures"), std::string::npos) << hint;
}

/// The pattern on a receiver that covers the frame, in shadow (alpha 0.5) at x 20..99,
/// y 20..69, with the AOVs the shadow hint reads and the shadow alpha in the metadata; the
/// shadowed pixels darkened by `darkening` instead of the alpha.
Image shadowFrame(double darkening) {
    Image im = reference();
    const std::size_t mirror = im.addChannel(aov::kMirror);
    const std::size_t receiver = im.addChannel(aov::kReceiver);
    const std::size_t shadow = im.addChannel(aov::kShadow);
    (void)mirror;
    for (int y = 0; y < kH; ++y)
        for (int x = 0; x < kW; ++x) {
            im.at(receiver, x, y) = 1.0f;
            if (x < 20 || x > 99 || y < 20 || y > 69) continue;
            im.at(shadow, x, y) = 1.0f;
            for (std::size_t c = 0; c < 3; ++c) im.at(c, x, y) *= float(1.0 - darkening);
        }
    im.metadata()[aov::kMetaShadowAlpha] = "0.5";
    return im;
}

TEST(Hints, AShadowAlphaMultipliedInTwiceIsNamed) {
    // Straight alpha blended as premultiplied: the shadow darkens by alpha² = 0.25.
    const CompareResult r = compare(shadowFrame(0.5), shadowFrame(0.25), {});
    EXPECT_NE(firstHint(r).find("alpha multiplied in twice"), std::string::npos) << firstHint(r);
}

TEST(Hints, AShadowBlendedTwiceIsNoSetUpHint) {
    // (1 - alpha)^2: the shadow blended twice, which is the double_blend class.
    const CompareResult r = compare(shadowFrame(0.5), shadowFrame(0.75), {});
    for (const std::string& hint : r.hints)
        EXPECT_EQ(hint.find("shadows"), std::string::npos) << hint;
}

TEST(Hints, NoHintOnScatteredSpeckle) {
    // A correct image with speckle, as a coarser rasterizer leaves in minified textures: 0.4 %
    // of the pixels off by 8/255 either way.
    const Image ref = reference();
    Image test = ref;
    std::mt19937 random(3);
    std::uniform_int_distribution<int> px(0, kW * kH - 1);
    for (int k = 0; k < kW * kH / 250; ++k) {
        const int i = px(random);
        const float sign = (k % 2) ? 1.0f : -1.0f;
        for (std::size_t c = 0; c < 3; ++c) {
            float& v = test.channel(c)[std::size_t(i)];
            v = srgbToLinear(std::clamp(linearToSrgb(v) + sign * 8.0f / 255.0f, 0.0f, 1.0f));
        }
    }
    const CompareResult r = compare(ref, test, {});
    ASSERT_GT(r.metrics.pixelsOverFail, 0u);
    EXPECT_TRUE(r.hints.empty()) << firstHint(r);
}

/// The images of the tests above, one per set-up mistake, and correct images: the matrix of
/// which hint fires on which. Each mistake's hint must come first on its own image and appear
/// on no other; a correct image gets no hint. The matrix is printed (ctest -V -R HintMatrix).
TEST(Hints, HintMatrixEachFiresOnItsMistakeOnly) {
    struct Case {
        const char* name;
        Image ref, test;
        const char* phrase;  // what its hint says; nullptr for a correct image
    };
    const auto linearStoredAsSrgb = [] {
        Image t = reference();
        for (std::size_t c = 0; c < 3; ++c)
            for (float& v : t.channel(c)) v = srgbToLinear(v);
        return t;
    };
    const auto encodedTwice = [] {
        Image t = reference();
        for (std::size_t c = 0; c < 3; ++c)
            for (float& v : t.channel(c)) v = linearToSrgb(v);
        return t;
    };
    const auto halfPixel = [](bool offset) {
        std::mt19937 random(5);
        std::uniform_real_distribution<float> unit(0.05f, 0.95f);
        Image ref(kW, kH);
        for (std::size_t c = 0; c < 3; ++c)
            for (float& v : ref.channel(c)) v = unit(random);
        if (!offset) return ref;
        Image test = ref;
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x)
                for (std::size_t c = 0; c < 3; ++c) {
                    const int x1 = std::min(x + 1, kW - 1), y1 = std::min(y + 1, kH - 1);
                    test.at(c, x, y) = 0.25f * (ref.at(c, x, y) + ref.at(c, x1, y) +
                                                ref.at(c, x, y1) + ref.at(c, x1, y1));
                }
        return test;
    };
    const double aspect = double(kW) / kH;
    std::vector<Case> cases;
    cases.push_back({"vertical flip", reference(), render([](double u, double v) {
                         return std::pair{u, kH - v};
                     }),
                     "flipped vertically"});
    cases.push_back({"horizontal flip", reference(), render([](double u, double v) {
                         return std::pair{kW - u, v};
                     }),
                     "flipped horizontally"});
    cases.push_back(
        {"sRGB not encoded", reference(), linearStoredAsSrgb(), "encoded to sRGB once more"});
    cases.push_back(
        {"sRGB encoded twice", reference(), encodedTwice(), "decoded from sRGB once more"});
    cases.push_back({"textures not decoded", litTexture(false), litTexture(true),
                     "textures' texels decoded from sRGB"});
    cases.push_back(
        {"half-pixel offset", halfPixel(false), halfPixel(true), "half a pixel (+0.5, +0.5)"});
    cases.push_back({"horizontal fov", reference(), render([aspect](double u, double v) {
                         return std::pair{kW / 2.0 + (u - kW / 2.0) / aspect,
                                          kH / 2.0 + (v - kH / 2.0) / aspect};
                     }),
                     "the vertical field of view used as the horizontal one"});
    cases.push_back({"wrong aspect", reference(), render([](double u, double v) {
                         return std::pair{kW / 2.0 + (u - kW / 2.0) * 0.75, v};
                     }),
                     "stretched 1.33× horizontally"});
    cases.push_back(
        {"premultiplied alpha", shadowFrame(0.5), shadowFrame(0.25), "alpha multiplied in twice"});
    cases.push_back({"correct pattern", reference(), reference(), nullptr});
    cases.push_back({"correct texture", litTexture(false), litTexture(false), nullptr});
    cases.push_back({"correct noise", halfPixel(false), halfPixel(false), nullptr});
    cases.push_back({"correct shadow", shadowFrame(0.5), shadowFrame(0.5), nullptr});

    // Columns: the hint of mistake n (its row's number).
    std::string table = fmt::format("{:<26}", "image \\ hint of");
    int column = 0;
    for (const Case& h : cases)
        if (h.phrase) table += fmt::format("{:>3}", ++column);
    table += "\n";
    int row = 0;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const CompareResult r = compare(c.ref, c.test, {});
        table += fmt::format("{:<26}", c.phrase ? fmt::format("{} {}", ++row, c.name) : c.name);
        for (const Case& h : cases) {
            if (!h.phrase) continue;
            bool fires = false;
            for (const std::string& hint : r.hints)
                fires = fires || hint.find(h.phrase) != std::string::npos;
            table += fires ? "  X" : "  .";
            EXPECT_EQ(fires, &h == &c)
                << h.name << ": " << fmt::format("{}", fmt::join(r.hints, " | "));
        }
        table += "\n";
        if (c.phrase)
            EXPECT_NE(firstHint(r).find(c.phrase), std::string::npos) << firstHint(r);
        else
            EXPECT_TRUE(r.hints.empty()) << firstHint(r);
    }
    std::cout << table;
}

TEST(Perceptual, YeesMetricIsReportedButNeverDecides) {
    const Image ref = reference();
    Image test = ref;
    for (int y = 40; y < 60; ++y)
        for (int x = 40; x < 60; ++x) test.at(1, x, y) = 0.0f;
    CompareConfig withYee;
    withYee.perceptual = true;
    const CompareResult plain = compare(ref, test, {}), yee = compare(ref, test, withYee);
    ASSERT_TRUE(yee.perceptual);
    EXPECT_FALSE(plain.perceptual);
    EXPECT_GT(yee.perceptual->pixelsFailed, 0u);
    EXPECT_LE(yee.perceptual->pixelsFailed, std::size_t(kW * kH));
    EXPECT_EQ(yee.status, plain.status);
    EXPECT_EQ(yee.reason, plain.reason);
}

}  // namespace
}  // namespace stencilref::compare
