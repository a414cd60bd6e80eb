// The generic comparison: counts and metrics of pairs whose differences are known by
// construction, OpenImageIO's compare as a second opinion, the verdict without AOVs, the
// nonfinite values, and the refusals of bad or incomparable inputs.

#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <gtest/gtest.h>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/error.h"
#include "tests/compare/support.h"

namespace stencilref::compare {
namespace {

using testing::setSrgb;
using testing::srgbImage;

constexpr float kStep = 1.0f / 255.0f;
/// OpenImageIO's vectorised sRGB curve is within 1e-5 of the exact one.
constexpr double kSrgbSlack = 2e-5;

/// The sRGB colour planes of `image` as an OpenImageIO buffer, encoded with core's exact curve.
OIIO::ImageBuf srgbBuffer(const Image& image) {
    OIIO::ImageBuf buffer(OIIO::ImageSpec(image.width(), image.height(), 3, OIIO::TypeDesc::FLOAT));
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            float rgb[3];
            for (std::size_t c = 0; c < 3; ++c) rgb[c] = linearToSrgb(image.at(c, x, y));
            buffer.setpixel(x, y, rgb, 3);
        }
    return buffer;
}

/// 64 × 48 mid grey; the test raises G by 10/255 on 37 pixels and B by 2/255 on 20 others.
struct KnownPair {
    Image ref = srgbImage(64, 48, 0.5f, 0.5f, 0.5f);
    Image test = ref;
    KnownPair() {
        for (int k = 0; k < 37; ++k) setSrgb(test, 5 + k, 7, 0.5f, 0.5f + 10 * kStep, 0.5f);
        for (int k = 0; k < 20; ++k) setSrgb(test, 3 + k, 30, 0.5f, 0.5f, 0.5f + 2 * kStep);
    }
};

TEST(Metrics, KnownDifferencesGiveExactlyTheirCountsAndMetrics) {
    const KnownPair p;
    const CompareResult r = compare(p.ref, p.test, {});
    const double n = 64.0 * 48.0;
    EXPECT_EQ(r.metrics.pixels, 3072u);
    EXPECT_EQ(r.metrics.finitePixels, 3072u);
    EXPECT_EQ(r.metrics.pixelsOverFail, 37u);
    EXPECT_EQ(r.metrics.pixelsOverWarn, 57u);
    // Mean and RMSE over every value of R, G and B.
    const double sum = 37 * 10.0 / 255 + 20 * 2.0 / 255;
    const double squares = 37 * std::pow(10.0 / 255, 2) + 20 * std::pow(2.0 / 255, 2);
    EXPECT_NEAR(r.metrics.meanError, sum / (3 * n), kSrgbSlack / 100);
    const double rmse = std::sqrt(squares / (3 * n));
    EXPECT_NEAR(r.metrics.rmse, rmse, kSrgbSlack / 10);
    ASSERT_TRUE(r.metrics.psnr);
    EXPECT_NEAR(*r.metrics.psnr, 20 * std::log10(1.0 / rmse), 1e-2);
    EXPECT_EQ(r.metrics.psnrPeak, 1.0);
    // The first of the largest: (5, 7), channel G, both values in sRGB.
    EXPECT_NEAR(r.metrics.maxError.value, 10.0 / 255, kSrgbSlack);
    EXPECT_EQ(r.metrics.maxError.x, 5);
    EXPECT_EQ(r.metrics.maxError.y, 7);
    EXPECT_EQ(r.metrics.maxError.channel, "G");
    EXPECT_NEAR(r.metrics.maxError.reference, 0.5, kSrgbSlack);
    EXPECT_NEAR(r.metrics.maxError.test, 0.5 + 10.0 / 255, kSrgbSlack);
    // 3015 zeros, 20 of 2/255, 37 of 10/255: ranks 1536, 2919 and 3042.
    EXPECT_EQ(r.metrics.p50, 0.0);
    EXPECT_EQ(r.metrics.p95, 0.0);
    EXPECT_NEAR(r.metrics.p99, 10.0 / 255, kSrgbSlack);
    EXPECT_EQ(r.status, Status::Fail);
    EXPECT_EQ(r.exitCode(), 1);
    EXPECT_FALSE(r.diagnosis.ran);
}

TEST(Metrics, OpenImageIOsCompareAgrees) {
    const KnownPair p;
    const CompareResult r = compare(p.ref, p.test, {});
    const auto oiio = OIIO::ImageBufAlgo::compare(srgbBuffer(p.ref), srgbBuffer(p.test),
                                                  3.0f * kStep, 1.0f * kStep);
    EXPECT_EQ(r.metrics.pixelsOverFail, std::size_t(oiio.nfail));
    // Both count the failing pixels among those over the warn threshold.
    EXPECT_EQ(r.metrics.pixelsOverWarn, std::size_t(oiio.nwarn));
    EXPECT_NEAR(r.metrics.meanError, oiio.meanerror, 1e-6);
    EXPECT_NEAR(r.metrics.rmse, oiio.rms_error, 1e-6);
    EXPECT_NEAR(*r.metrics.psnr, oiio.PSNR, 1e-2);
    EXPECT_NEAR(r.metrics.maxError.value, oiio.maxerror, kSrgbSlack);
    EXPECT_EQ(r.metrics.maxError.x, oiio.maxx);
    EXPECT_EQ(r.metrics.maxError.y, oiio.maxy);
    EXPECT_EQ(r.metrics.maxError.channel, "RGB"[oiio.maxc] + std::string());
}

TEST(Metrics, RandomPairAgreesWithOpenImageIO) {
    // Differences of every size, in every channel.
    std::mt19937 random(11);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), small(-0.03f, 0.03f);
    Image ref(40, 30), test(40, 30);
    for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t i = 0; i < ref.pixelCount(); ++i) {
            ref.channel(c)[i] = unit(random);
            test.channel(c)[i] = std::clamp(ref.channel(c)[i] + small(random), 0.0f, 1.0f);
        }
    const CompareResult r = compare(ref, test, {});
    const auto oiio =
        OIIO::ImageBufAlgo::compare(srgbBuffer(ref), srgbBuffer(test), 3.0f * kStep, 1.0f * kStep);
    // Values within 1e-5 of a threshold may land either side; there are few.
    EXPECT_NEAR(double(r.metrics.pixelsOverFail), double(oiio.nfail), 3.0);
    EXPECT_NEAR(double(r.metrics.pixelsOverWarn), double(oiio.nwarn), 3.0);
    EXPECT_NEAR(r.metrics.meanError, oiio.meanerror, 1e-5);
    EXPECT_NEAR(r.metrics.rmse, oiio.rms_error, 1e-5);
    EXPECT_NEAR(r.metrics.maxError.value, oiio.maxerror, kSrgbSlack);
}

TEST(Metrics, LinearSpaceMeasuresTheStoredValues) {
    Image ref(8, 8, {0.2f, 0.2f, 0.2f});
    Image test = ref;
    test.at(2, 3, 4) = 0.2f + 5.0f / 255.0f;
    CompareConfig config;
    config.space = Space::Linear;
    const CompareResult r = compare(ref, test, config);
    EXPECT_EQ(r.metrics.pixelsOverFail, 1u);
    EXPECT_NEAR(r.metrics.maxError.value, 5.0 / 255, 1e-7);
    EXPECT_EQ(r.metrics.maxError.channel, "B");
    EXPECT_NEAR(r.metrics.maxError.reference, 0.2, 1e-7);
}

TEST(Metrics, SrgbComparesWhatADisplayShowsOfOverBrightValues) {
    // A reference at linear 1.5 and its PNG screenshot (1.0, all an 8-bit encoder keeps) look
    // the same: white. Linear space still sees the difference of 0.5.
    Image ref(4, 4, {1.5f, 0.5f, -0.25f});
    Image screenshot(4, 4, {1.0f, 0.5f, 0.0f});
    EXPECT_EQ(compare(ref, screenshot, {}).metrics.pixelsOverWarn, 0u);
    CompareConfig linear;
    linear.space = Space::Linear;
    const CompareResult r = compare(ref, screenshot, linear);
    EXPECT_EQ(r.metrics.pixelsOverFail, 16u);
    EXPECT_NEAR(r.metrics.maxError.value, 0.5, 1e-7);
}

TEST(Metrics, AWarnOnlyDifferenceWarnsAndExitsZero) {
    Image ref = srgbImage(16, 16, 0.3f, 0.6f, 0.9f);
    Image test = ref;
    setSrgb(test, 4, 4, 0.3f + 2 * kStep, 0.6f, 0.9f);
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.metrics.pixelsOverFail, 0u);
    EXPECT_EQ(r.metrics.pixelsOverWarn, 1u);
    EXPECT_EQ(r.status, Status::Warn);
    EXPECT_EQ(r.exitCode(), 0);
    CompareConfig strict;
    strict.warnAsError = true;
    EXPECT_EQ(compare(ref, test, strict).status, Status::Fail);
}

TEST(Metrics, AWarningIsDecidedWhetherOrNotAPixelFails) {
    // idiff reports a warning only when something also fails; here nothing fails.
    Image ref = srgbImage(16, 16, 0.5f, 0.5f, 0.5f);
    Image test = ref;
    for (int x = 0; x < 16; ++x) setSrgb(test, x, 0, 0.5f, 0.5f + 1.5f * kStep, 0.5f);
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.status, Status::Warn);
    EXPECT_EQ(r.metrics.pixelsOverWarn, 16u);
}

TEST(Metrics, IdenticalImagesPassWithNoPsnr) {
    const Image ref = srgbImage(5, 3, 0.1f, 0.2f, 0.3f);
    const CompareResult r = compare(ref, ref, {});
    EXPECT_EQ(r.status, Status::Pass);
    EXPECT_EQ(r.metrics.rmse, 0.0);
    EXPECT_FALSE(r.metrics.psnr);
    EXPECT_EQ(r.metrics.maxError.value, 0.0);
}

TEST(Metrics, OneNanFails) {
    Image ref = srgbImage(10, 10, 0.5f, 0.5f, 0.5f);
    Image test = ref;
    test.at(0, 2, 3) = std::numeric_limits<float>::quiet_NaN();
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.status, Status::Fail);
    EXPECT_EQ(r.metrics.nonfinitePixels, 1u);
    ASSERT_EQ(r.metrics.nonfinite.size(), 1u);
    EXPECT_EQ(r.metrics.nonfinite[0].channel, "R");
    EXPECT_EQ(r.metrics.nonfinite[0].test, 1u);
    EXPECT_EQ(r.metrics.nonfinite[0].reference, 0u);
    // The metrics leave the pixel out and stay numbers.
    EXPECT_EQ(r.metrics.finitePixels, 99u);
    EXPECT_EQ(r.metrics.meanError, 0.0);
    EXPECT_EQ(r.metrics.p99, 0.0);
}

TEST(Metrics, TwoNansFailAndAreCountedPerChannel) {
    Image ref = srgbImage(10, 10, 0.5f, 0.5f, 0.5f);
    Image test = ref;
    test.at(1, 2, 3) = std::numeric_limits<float>::quiet_NaN();
    test.at(2, 7, 3) = std::numeric_limits<float>::quiet_NaN();
    ref.at(2, 9, 9) = std::numeric_limits<float>::infinity();
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.status, Status::Fail);
    EXPECT_EQ(r.metrics.nonfinitePixels, 3u);
    ASSERT_EQ(r.metrics.nonfinite.size(), 2u);
    EXPECT_EQ(r.metrics.nonfinite[0].channel, "G");
    EXPECT_EQ(r.metrics.nonfinite[0].test, 1u);
    EXPECT_EQ(r.metrics.nonfinite[1].channel, "B");
    EXPECT_EQ(r.metrics.nonfinite[1].test, 1u);
    EXPECT_EQ(r.metrics.nonfinite[1].reference, 1u);
}

TEST(Metrics, AnImageFullOfNansFailsWithoutNanMetrics) {
    Image ref = srgbImage(4, 4, 0.5f, 0.5f, 0.5f);
    Image test(4, 4, {std::nanf(""), std::nanf(""), std::nanf("")});
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.status, Status::Fail);
    EXPECT_EQ(r.metrics.nonfinitePixels, 16u);
    EXPECT_EQ(r.metrics.finitePixels, 0u);
    EXPECT_NE(r.reason.find("16 with NaN or Inf"), std::string::npos) << r.reason;
}

TEST(Metrics, EqualInfiniteDepthsDifferByZero) {
    Image ref(6, 1), test(6, 1);
    const float inf = std::numeric_limits<float>::infinity();
    for (Image* image : {&ref, &test}) image->addChannel(aov::kZ, inf);
    test.at(*test.findChannel(aov::kZ), 2, 0) = 3.0f;  // a surface where the reference has none
    test.at(*test.findChannel(aov::kZ), 4, 0) = -inf;  // never a depth
    CompareConfig config;
    config.channels = {{aov::kZ, 0.0}};
    const CompareResult r = compare(ref, test, config);
    EXPECT_EQ(r.metrics.pixelsOverFail, 2u);
    EXPECT_EQ(r.metrics.nonfinitePixels, 1u);
    ASSERT_EQ(r.metrics.nonfinite.size(), 1u);
    EXPECT_EQ(r.metrics.nonfinite[0].channel, "Z");
    EXPECT_EQ(r.metrics.nonfinite[0].test, 1u);
    ASSERT_EQ(r.channels.size(), 1u);
    EXPECT_EQ(r.channels[0].pixelsOverTolerance, 1u);
    EXPECT_EQ(r.channels[0].maxError.x, 2);
    EXPECT_TRUE(std::isinf(r.channels[0].maxError.value));
}

TEST(Metrics, AovChannelsAreComparedRawWithTheirTolerance) {
    Image ref(8, 8), test(8, 8);
    ref.addChannel(aov::kObjectId, 2.0f);
    test.addChannel(aov::kObjectId, 2.0f);
    for (int x = 0; x < 5; ++x) test.at(*test.findChannel(aov::kObjectId), x, 6) = 3.0f;
    CompareConfig exact;
    exact.channels = {{aov::kObjectId, 0.0}};
    const CompareResult r = compare(ref, test, exact);
    EXPECT_EQ(r.metrics.pixelsOverFail, 5u);
    EXPECT_EQ(r.channels[0].pixelsOverTolerance, 5u);
    EXPECT_EQ(r.channels[0].maxError.value, 1.0);
    EXPECT_EQ(r.channels[0].maxError.y, 6);
    EXPECT_EQ(r.status, Status::Fail);
    CompareConfig loose;
    loose.channels = {{aov::kObjectId, 1.0}};
    EXPECT_EQ(compare(ref, test, loose).metrics.pixelsOverFail, 0u);
}

TEST(Metrics, AlphaIsComparedOnlyWhenAsked) {
    Image ref(4, 4), test(4, 4);
    test.at(3, 1, 1) = 0.5f;
    EXPECT_EQ(compare(ref, test, {}).status, Status::Pass);
    CompareConfig config;
    config.compareAlpha = true;
    const CompareResult r = compare(ref, test, config);
    EXPECT_EQ(r.metrics.pixelsOverFail, 1u);
    EXPECT_EQ(r.metrics.maxError.channel, "A");
    EXPECT_NEAR(r.metrics.maxError.value, 0.5, 1e-7);  // raw, never sRGB-encoded
}

TEST(Metrics, FailPercentAllowsThatShareWithoutAovs) {
    const KnownPair p;  // 37 of 3072 pixels fail: 1.2 %
    CompareConfig two;
    two.failPercent = 2.0;
    EXPECT_EQ(compare(p.ref, p.test, two).status, Status::Warn);
    CompareConfig one;
    one.failPercent = 1.0;
    EXPECT_EQ(compare(p.ref, p.test, one).status, Status::Fail);
}

TEST(Metrics, SameBytesForOneAndFourThreads) {
    std::mt19937 random(3);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Image ref(257, 131), test(257, 131);
    for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t i = 0; i < ref.pixelCount(); ++i) {
            ref.channel(c)[i] = unit(random);
            test.channel(c)[i] = unit(random);
        }
    CompareConfig one, four;
    one.threads = 1;
    four.threads = 4;
    const CompareResult a = compare(ref, test, one), b = compare(ref, test, four);
    const auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    EXPECT_TRUE(same(a.metrics.meanError, b.metrics.meanError));
    EXPECT_TRUE(same(a.metrics.rmse, b.metrics.rmse));
    EXPECT_TRUE(same(a.metrics.p50, b.metrics.p50));
    EXPECT_TRUE(same(a.metrics.p99, b.metrics.p99));
    EXPECT_EQ(a.metrics.pixelsOverFail, b.metrics.pixelsOverFail);
    EXPECT_EQ(a.metrics.maxError.x, b.metrics.maxError.x);
    EXPECT_EQ(a.metrics.maxError.y, b.metrics.maxError.y);
}

TEST(Metrics, BandsGiveTheSameBytesAsTheWholeImage) {
    // NaNs, AOV channels and differences of every size, fed in bands of 1, 7 and all rows.
    std::mt19937 random(9);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    Image ref(53, 29), test(53, 29);
    ref.addChannel(aov::kObjectId);
    test.addChannel(aov::kObjectId);
    for (std::size_t c = 0; c < 5; ++c)
        for (std::size_t i = 0; i < ref.pixelCount(); ++i) {
            ref.channel(c)[i] = c == 4 ? float(i % 3) : unit(random);
            test.channel(c)[i] =
                c == 4 ? float(i % 5 == 0) : ref.channel(c)[i] + 0.02f * unit(random);
        }
    test.at(1, 7, 3) = std::numeric_limits<float>::quiet_NaN();
    CompareConfig config;
    config.channels = {{aov::kObjectId, 0.5}};
    config.keepClassMap = true;
    const CompareResult whole = compare(ref, test, config);
    const auto same = [](double x, double y) { return std::memcmp(&x, &y, sizeof x) == 0; };
    for (const int height : {1, 7, 29}) {
        SCOPED_TRACE(height);
        BandComparison bands(headerOf(ref), headerOf(test), config);
        for (int y = 0; y < 29; y += height) {
            const int rows = std::min(height, 29 - y);
            Image rb(53, height), tb(53, height);
            for (Image* b : {&rb, &tb}) b->addChannel(aov::kObjectId);
            for (std::size_t c = 0; c < 5; ++c)
                for (int r = 0; r < rows; ++r)
                    for (int x = 0; x < 53; ++x) {
                        rb.at(c, x, r) = ref.at(c, x, y + r);
                        tb.at(c, x, r) = test.at(c, x, y + r);
                    }
            bands.addRows(rb, tb, y, rows);
        }
        const CompareResult r = bands.finish();
        EXPECT_TRUE(same(r.metrics.meanError, whole.metrics.meanError));
        EXPECT_TRUE(same(r.metrics.rmse, whole.metrics.rmse));
        EXPECT_TRUE(same(r.metrics.p95, whole.metrics.p95));
        EXPECT_EQ(r.metrics.pixelsOverFail, whole.metrics.pixelsOverFail);
        EXPECT_EQ(r.metrics.pixelsOverWarn, whole.metrics.pixelsOverWarn);
        EXPECT_EQ(r.metrics.nonfinitePixels, 1u);
        EXPECT_EQ(r.metrics.maxError.x, whole.metrics.maxError.x);
        EXPECT_EQ(r.metrics.maxError.y, whole.metrics.maxError.y);
        EXPECT_EQ(r.channels[0].pixelsOverTolerance, whole.channels[0].pixelsOverTolerance);
        EXPECT_EQ(r.channels[0].maxError.y, whole.channels[0].maxError.y);
        EXPECT_EQ(r.classMap, whole.classMap);
        EXPECT_EQ(r.status, whole.status);
        EXPECT_EQ(r.reason, whole.reason);
    }
}

TEST(Metrics, OnePixelWideImagesWork) {
    Image ref = srgbImage(1, 50, 0.4f, 0.4f, 0.4f);
    Image test = ref;
    setSrgb(test, 0, 49, 0.4f, 0.4f, 0.4f + 20 * kStep);
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.metrics.pixelsOverFail, 1u);
    EXPECT_EQ(r.metrics.maxError.y, 49);
    EXPECT_EQ(r.metrics.maxError.x, 0);
}

TEST(Metrics, SixteenThousandPixelWideImagesWork) {
    Image ref = srgbImage(16384, 2, 0.4f, 0.4f, 0.4f);
    Image test = ref;
    setSrgb(test, 16383, 1, 0.4f + 20 * kStep, 0.4f, 0.4f);
    setSrgb(test, 9000, 0, 0.4f + 4 * kStep, 0.4f, 0.4f);
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.metrics.pixelsOverFail, 2u);
    EXPECT_EQ(r.metrics.maxError.x, 16383);
    EXPECT_EQ(r.metrics.maxError.y, 1);
}

// ---------------------------------------------------------------------------------------------
// Refusals

CompareConfig named() {
    CompareConfig c;
    c.referenceName = "ref.exr";
    c.testName = "test.exr";
    return c;
}

TEST(Refusals, DifferentSizesNameBothSizes) {
    try {
        compare(Image(64, 48), Image(32, 48), named());
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "test.exr");
        EXPECT_EQ(e.message(), "the image is 32×48 but ref.exr is 64×48: sizes must match");
    }
}

TEST(Refusals, AnAskedChannelMissingFromEitherImageIsNamed) {
    Image ref(4, 4), test(4, 4);
    test.addChannel(aov::kStencil);
    CompareConfig c = named();
    c.channels = {{aov::kStencil, 0.0}};
    try {
        compare(ref, test, c);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_EQ(e.file(), "ref.exr");
        EXPECT_NE(e.message().find("no channel 'stencil'"), std::string::npos) << e.message();
    }
}

/// The error compare() throws for this pair, or "" when it throws none.
std::string refusal(const Image& ref, const Image& test, CompareConfig c = named()) {
    try {
        compare(ref, test, c);
    } catch (const Error& e) {
        return e.what();
    }
    return "";
}

TEST(Refusals, DifferentSamplingIsRefusedEvenWhenForced) {
    Image ref(4, 4), test(4, 4);
    ref.metadata() = testing::renderMetadata("raytrace");
    test.metadata() = testing::renderMetadata("raster");
    EXPECT_EQ(refusal(ref, test), "");
    test.metadata()[aov::kMetaSpp] = "2";
    test.metadata()[aov::kMetaOffsets] = "0.5,0.5;0.25,0.75";
    CompareConfig forced = named();
    forced.force = true;
    EXPECT_NE(refusal(ref, test, forced).find("test.exr: sampling differs: spp 2"),
              std::string::npos)
        << refusal(ref, test, forced);
    test.metadata()[aov::kMetaSpp] = "1";
    test.metadata()[aov::kMetaOffsets] = "0.25,0.5";
    EXPECT_NE(refusal(ref, test).find("sampling differs"), std::string::npos);
}

TEST(Refusals, AnotherSceneOrShadowAlphaIsRefusedUnlessForced) {
    Image ref(4, 4), test(4, 4);
    ref.metadata() = testing::renderMetadata("raytrace", "0.5", "00ff");
    test.metadata() = testing::renderMetadata("raster", "0.5", "abcd");
    EXPECT_NE(refusal(ref, test).find("different scene (sceneHash abcd"), std::string::npos);
    CompareConfig forced = named();
    forced.force = true;
    const CompareResult r = compare(ref, test, forced);
    ASSERT_EQ(r.notes.size(), 1u);
    EXPECT_NE(r.notes[0].find("different scenes"), std::string::npos);

    test.metadata() = testing::renderMetadata("raster", "0.3", "00ff");
    EXPECT_NE(refusal(ref, test).find("shadow alpha differs (0.3 here, 0.5 in ref.exr)"),
              std::string::npos)
        << refusal(ref, test);
    EXPECT_EQ(refusal(ref, test, forced), "");
}

TEST(Refusals, ADifferentMaxDepthIsComparedAndReported) {
    Image ref(4, 4), test(4, 4);
    ref.metadata() = testing::renderMetadata("raytrace");
    ref.metadata()[aov::kMetaMaxDepth] = "4";
    test.metadata() = testing::renderMetadata("raster");
    const CompareResult r = compare(ref, test, named());
    EXPECT_EQ(r.status, Status::Pass);
    ASSERT_EQ(r.notes.size(), 1u);
    EXPECT_NE(r.notes[0].find("maxDepth differs (4 in the reference, 1 in the test)"),
              std::string::npos);
    EXPECT_EQ(r.provenance.referenceMaxDepth, 4);
}

TEST(Refusals, AnImageWithoutMetadataHasUnknownProvenance) {
    Image ref(4, 4), test(4, 4);
    ref.metadata() = testing::renderMetadata("raytrace");
    const CompareResult r = compare(ref, test, named());
    EXPECT_TRUE(r.provenance.referenceKnown);
    EXPECT_FALSE(r.provenance.testKnown);
    ASSERT_EQ(r.notes.size(), 1u);
    EXPECT_EQ(r.notes[0],
              "test.exr has no stencilref metadata: its provenance (scene, sampling, renderer) "
              "is unknown");
}

TEST(Refusals, MetadataThatContradictsItselfNamesTheFile) {
    Image ref(4, 4), test(4, 4);
    ref.metadata() = testing::renderMetadata("raytrace");
    test.metadata() = testing::renderMetadata("raster");
    test.metadata()[aov::kMetaSpp] = "2";  // but one offset
    EXPECT_EQ(refusal(ref, test),
              "test.exr: metadata contradicts itself: spp is 2 but sampleOffsets lists 1 offsets");
    test.metadata() = testing::renderMetadata("raster");
    Image layered = test;
    layered.addChannel(aov::kShadowLayers);  // but layers is 'off'
    EXPECT_EQ(refusal(ref, layered),
              "test.exr: metadata contradicts itself: layers is 'off' but the image has a "
              "shadowLayers channel");
    // The reverse, 'on' without the channel, is a converted copy's: set aside with a note
    // (Metadata.LayersOfADroppedChannelAreSetAsideWithANoteAndOtherDisagreementStillRefused).
    test.metadata() = testing::renderMetadata("raster");
    test.metadata()[aov::kMetaShadowAlpha] = "half";
    EXPECT_NE(refusal(ref, test).find("shadowAlpha is 'half'"), std::string::npos);
    test.metadata() = testing::renderMetadata("raster");
    ref.addChannel(aov::virtualChannel(2, 'R'));
    ref.addChannel(aov::virtualChannel(2, 'B'));
    EXPECT_EQ(refusal(ref, test),
              "ref.exr: channel 'virtual2.R' is there but 'virtual2.G' is not: a virtual image "
              "has R, G and B");
}

TEST(Maps, DiffMapColoursPixelsAlikeInGroupsOfFourAndInARowsRemainder) {
    // 7 pixels a row: x 0..3 are one group of four, x 4..6 the remainder.
    const Image ref = srgbImage(7, 2, 0.5f, 0.5f, 0.5f);
    Image test = ref;
    for (const int x : {1, 5}) setSrgb(test, x, 0, 0.5f, 0.5f + 17 * kStep, 0.5f);
    for (const int x : {2, 6}) test.at(1, x, 1) = std::numeric_limits<float>::quiet_NaN();
    // 17/255 × 5 = 1/3 of full scale: level 85 of the ramp, pure red.
    const DisplayImage map = makeDiffMap(ref, test, {}, 5.0);
    using Colour = DisplayImage::Colour;
    for (const int x : {1, 5}) EXPECT_EQ(map.at(x, 0), (Colour{255, 0, 0})) << x;
    for (const int x : {2, 6}) EXPECT_EQ(map.at(x, 1), (Colour{255, 0, 255})) << x;  // nonfinite
    for (const int x : {0, 3, 4}) EXPECT_EQ(map.at(x, 0), (Colour{0, 0, 0})) << x;
    // Twice the difference: 2/3 of full scale, level 170 of the ramp, pure yellow.
    EXPECT_EQ(makeDiffMap(ref, test, {}, 10.0).at(1, 0), (Colour{255, 255, 0}));
}

TEST(Maps, ClassMapPaintsClassesOverTheReferenceDimmed) {
    // Grey 0.6 in sRGB is level 153; passing pixels show 35 % of it: 53.55, level 54.
    const Image ref = srgbImage(4, 1, 0.6f, 0.6f, 0.6f);
    CompareResult result;
    result.classMap = {ArtifactClass::None, ArtifactClass::MirrorLeak, ArtifactClass::None,
                       ArtifactClass::Other};
    const DisplayImage map = makeClassMap(ref, result);
    using Colour = DisplayImage::Colour;
    EXPECT_EQ(map.at(0, 0), (Colour{54, 54, 54}));
    EXPECT_EQ(map.at(2, 0), (Colour{54, 54, 54}));
    EXPECT_EQ(map.at(1, 0), classColour(ArtifactClass::MirrorLeak));
    EXPECT_EQ(map.at(3, 0), (Colour{255, 255, 255}));  // other: white, as docs/compare.md says
}

}  // namespace
}  // namespace stencilref::compare
