// The technique's diagnosis on a synthetic frame whose regions are known: every class of the
// order, the two-way edge match, the blend count k, the inputs a class needs and the verdict
// rules. Each test changes known rectangles of the test image and checks the class counts
// against their areas.

#include <cmath>
#include <limits>
#include <string>

#include <gtest/gtest.h>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/image.h"
#include "tests/compare/support.h"
#include "tests/support/run_cli.h"

namespace stencilref::compare {
namespace {

using Rgb = std::array<float, 3>;

/// An inclusive rectangle, row 0 at the top.
struct Rect {
    int x0, y0, x1, y1;
    int area() const { return (x1 - x0 + 1) * (y1 - y0 + 1); }
};

Rgb scaled(const Rgb& c, float f) { return {c[0] * f, c[1] * f, c[2] * f}; }

void fillColour(Image& image, const Rect& r, const Rgb& linear) {
    for (int y = r.y0; y <= r.y1; ++y)
        for (int x = r.x0; x <= r.x1; ++x)
            for (std::size_t c = 0; c < 3; ++c) image.at(c, x, y) = linear[c];
}

void fill(Image& image, const char* channel, const Rect& r, float value) {
    const std::size_t c = *image.findChannel(channel);
    for (int y = r.y0; y <= r.y1; ++y)
        for (int x = r.x0; x <= r.x1; ++x) image.at(c, x, y) = value;
}

/// A 96 × 64 frame (linear colours):
///   sky everywhere (objectId 0, Z = +inf);
///   a receiver (objectId 1) at x 0..59, y 32..63, lit colour kLit, Z rising gently;
///   its shadow at x 10..39, y 40..55: half the lit colour (alpha 0.5), two layers;
///   a caster (objectId 2) at x 12..27, y 8..22;
///   a mirror (objectId 3) at x 66..89, y 6..57 showing the reflected caster above y 26 and the
///   reflected receiver below, with a reflected shadow at x 70..81, y 40..50;
///   the mirror's virtual image: a dimmer sky with the reflected caster at x 30..45, y 4..20.
struct Frame {
    static constexpr int kWidth = 96, kHeight = 64;
    static constexpr Rgb kSky = {0.3f, 0.4f, 0.6f};
    static constexpr Rgb kLit = {0.6f, 0.5f, 0.4f};
    static constexpr Rgb kCaster = {0.7f, 0.2f, 0.2f};
    static constexpr Rgb kMirrorCaster = {0.5f, 0.15f, 0.15f};
    static constexpr Rgb kMirrorLit = {0.45f, 0.4f, 0.35f};
    static constexpr Rgb kVirtualSky = {0.25f, 0.35f, 0.5f};
    static constexpr Rect kReceiver = {0, 32, 59, 63};
    static constexpr Rect kShadow = {10, 40, 39, 55};
    static constexpr Rect kCasterRect = {12, 8, 27, 22};
    static constexpr Rect kMirror = {66, 6, 89, 57};
    static constexpr Rect kMirrorTop = {66, 6, 89, 25};
    static constexpr Rect kMirrorBottom = {66, 26, 89, 57};
    static constexpr Rect kMirrorShadow = {70, 40, 81, 50};
    static constexpr Rect kVirtualCaster = {30, 4, 45, 20};

    Image ref = make(true);

    /// The frame with or without the AOV channels and the virtual image.
    static Image make(bool aovs) {
        Image im(kWidth, kHeight, kSky);
        const float inf = std::numeric_limits<float>::infinity();
        if (aovs) {
            for (const char* name : {aov::kMirror, aov::kBounces, aov::kObjectId, aov::kReceiver,
                                     aov::kShadow, aov::kShadowLayers})
                im.addChannel(name);
            im.addChannel(aov::kZ, inf);
        }
        const auto set = [&](const char* channel, const Rect& r, float v) {
            if (aovs) fill(im, channel, r, v);
        };
        fillColour(im, kReceiver, kLit);
        set(aov::kObjectId, kReceiver, 1);
        set(aov::kReceiver, kReceiver, 1);
        if (aovs)
            for (int y = kReceiver.y0; y <= kReceiver.y1; ++y)
                fill(im, aov::kZ, {kReceiver.x0, y, kReceiver.x1, y}, 10.0f + 0.1f * float(63 - y));
        fillColour(im, kShadow, scaled(kLit, 0.5f));
        set(aov::kShadow, kShadow, 1);
        set(aov::kShadowLayers, kShadow, 2);
        fillColour(im, kCasterRect, kCaster);
        set(aov::kObjectId, kCasterRect, 2);
        set(aov::kZ, kCasterRect, 5);
        fillColour(im, kMirrorTop, kMirrorCaster);
        fillColour(im, kMirrorBottom, kMirrorLit);
        fillColour(im, kMirrorShadow, scaled(kMirrorLit, 0.5f));
        set(aov::kMirror, kMirror, 1);
        set(aov::kBounces, kMirror, 1);
        set(aov::kObjectId, kMirrorTop, 2);
        set(aov::kZ, kMirrorTop, 8);
        set(aov::kObjectId, kMirrorBottom, 1);
        set(aov::kReceiver, kMirrorBottom, 1);
        set(aov::kZ, kMirrorBottom, 12);
        set(aov::kShadow, kMirrorShadow, 1);
        set(aov::kShadowLayers, kMirrorShadow, 2);
        im.metadata() = testing::renderMetadata(aovs ? "raytrace" : "raster");
        if (aovs) {
            im.metadata()[aov::kMetaLayers] = "on";
            const std::size_t r = im.addChannel(aov::virtualChannel(3, 'R'));
            const std::size_t g = im.addChannel(aov::virtualChannel(3, 'G'));
            const std::size_t b = im.addChannel(aov::virtualChannel(3, 'B'));
            for (int y = 0; y < kHeight; ++y)
                for (int x = 0; x < kWidth; ++x) {
                    const bool obj = x >= kVirtualCaster.x0 && x <= kVirtualCaster.x1 &&
                                     y >= kVirtualCaster.y0 && y <= kVirtualCaster.y1;
                    const Rgb c = obj ? kMirrorCaster : kVirtualSky;
                    im.at(r, x, y) = c[0], im.at(g, x, y) = c[1], im.at(b, x, y) = c[2];
                }
        }
        return im;
    }

    /// A test image: the reference with its AOVs (as the rasterizer writes them, without the
    /// virtual image), or the colour alone (an engine's screenshot).
    Image test(bool aovs) const {
        Image t = make(aovs);
        if (aovs) {
            Image copy(kWidth, kHeight);
            for (const std::string& name : t.channelNames()) {
                if (name.starts_with("virtual")) continue;
                const std::size_t c = copy.addChannel(name);
                std::copy(t.channel(name).begin(), t.channel(name).end(), copy.channel(c).begin());
            }
            copy.metadata() = t.metadata();
            copy.metadata()[aov::kMetaRenderer] = "raster";
            return copy;
        }
        t.metadata().clear();  // no provenance
        return t;
    }
};

std::size_t count(const CompareResult& r, ArtifactClass cls) { return r.diagnosis.of(cls).pixels; }

/// Every class count of `r`, for messages.
std::string counts(const CompareResult& r) {
    std::string text;
    for (const ClassResult& c : r.diagnosis.classes)
        text += std::string(className(c.cls)) + "=" + std::to_string(c.pixels) + " ";
    return text + "| " + r.reason;
}

/// The one class that has pixels, when exactly one has.
bool onlyClass(const CompareResult& r, ArtifactClass cls, std::size_t pixels) {
    for (const ClassResult& c : r.diagnosis.classes)
        if (c.cls != cls && c.pixels != 0) return false;
    return count(r, cls) == pixels;
}

TEST(Diagnosis, ReferenceAgainstItselfPasses) {
    const Frame f;
    const CompareResult r = compare(f.ref, f.test(true), {});
    EXPECT_TRUE(r.diagnosis.ran);
    EXPECT_EQ(r.status, Status::Pass) << r.reason;
    EXPECT_EQ(r.metrics.pixelsOverFail, 0u);
}

TEST(Diagnosis, DoubleBlendIsExactlyTheRegionBlendedTwice) {
    const Frame f;
    Image test = f.test(true);
    const Rect twice = {16, 44, 23, 49};
    fillColour(test, twice, scaled(Frame::kLit, 0.25f));  // (1 − α)² · lit
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::DoubleBlend, std::size_t(twice.area()))) << counts(r);
    ASSERT_TRUE(r.diagnosis.of(ArtifactClass::DoubleBlend).box);
    EXPECT_EQ(r.diagnosis.of(ArtifactClass::DoubleBlend).box->x0, 16);
    EXPECT_EQ(r.diagnosis.of(ArtifactClass::DoubleBlend).box->y1, 49);
    EXPECT_EQ(r.diagnosis.doubleBlend.histogram, (std::map<int, std::size_t>{{2, 48}}));
    EXPECT_EQ(r.diagnosis.doubleBlend.fromLuminance, 48u);
    EXPECT_TRUE(r.diagnosis.doubleBlend.kEstimated);
    EXPECT_EQ(r.status, Status::Fail);
}

TEST(Diagnosis, ThreeBlendsGiveKOfThree) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {34, 50, 37, 53}, scaled(Frame::kLit, 0.125f));
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_EQ(count(r, ArtifactClass::DoubleBlend), 16u) << counts(r);
    EXPECT_EQ(r.diagnosis.doubleBlend.histogram, (std::map<int, std::size_t>{{3, 16}}));
}

TEST(Diagnosis, AnUnrelatedTextureChangeOfTheSameSizeIsNotDoubleBlending) {
    const Frame f;
    for (const Rect& where : {Rect{44, 34, 51, 39}, Rect{26, 42, 33, 47}}) {  // lit, shadowed
        Image test = f.test(true);
        const bool shadowed = where.x0 < 40;
        fillColour(test, where, shadowed ? Rgb{0.15f, 0.25f, 0.3f} : Rgb{0.3f, 0.5f, 0.6f});
        const CompareResult r = compare(f.ref, test, {});
        EXPECT_EQ(count(r, ArtifactClass::DoubleBlend), 0u) << counts(r);
        EXPECT_TRUE(onlyClass(r, ArtifactClass::Other, 48)) << counts(r);
    }
}

TEST(Diagnosis, ReflectedContentOutsideTheMirrorIsALeakByTheTestsBounces) {
    const Frame f;
    Image test = f.test(true);
    const Rect leak = {32, 10, 39, 17};
    fillColour(test, leak, Frame::kMirrorCaster);
    fill(test, aov::kBounces, leak, 1);
    fill(test, aov::kObjectId, leak, 2);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::MirrorLeak, 64)) << counts(r);
    EXPECT_EQ(r.status, Status::Fail);
}

TEST(Diagnosis, ReflectedContentOutsideTheMirrorIsALeakByTheVirtualImage) {
    const Frame f;
    Image test = f.test(false);  // a screenshot: colour only
    fillColour(test, {32, 10, 39, 17}, Frame::kMirrorCaster);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::MirrorLeak, 64)) << counts(r);
}

TEST(Diagnosis, AReflectedLeakSurvivesAPngRoundTrip) {
    const Frame f;
    Image test = f.test(false);
    fillColour(test, {32, 10, 39, 17}, Frame::kMirrorCaster);
    const auto path = stencilref::testing::scratchPath("diagnosis_test", "leak.png");
    writeImage(test, path);
    const CompareResult r = compare(f.ref, readImage(path), {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::MirrorLeak, 64)) << counts(r);
}

TEST(Diagnosis, WithoutTestAovsOrVirtualImagesALeakIsUndiagnosedAndFails) {
    const Frame f;
    Image ref = f.ref;
    Image bare(ref.width(), ref.height());  // the reference without its virtual channels
    for (const std::string& name : ref.channelNames())
        if (!name.starts_with("virtual")) {
            const std::size_t c = bare.addChannel(name);
            std::copy(ref.channel(name).begin(), ref.channel(name).end(), bare.channel(c).begin());
        }
    bare.metadata() = ref.metadata();
    Image test = f.test(false);
    fillColour(test, {32, 10, 39, 17}, Frame::kMirrorCaster);
    CompareConfig generous;
    generous.failPercent = 5.0;  // 64 pixels are 1 % of the frame: within this budget
    const CompareResult r = compare(bare, test, generous);
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Other, 64)) << counts(r);
    EXPECT_EQ(r.diagnosis.undiagnosedPixels, 64u);
    ASSERT_FALSE(r.diagnosis.notDiagnosable.empty());
    EXPECT_EQ(r.diagnosis.notDiagnosable[0].cls, ArtifactClass::MirrorLeak);
    EXPECT_EQ(r.status, Status::Fail) << r.reason;  // no budget for what could be a leak
    EXPECT_NE(r.reason.find("64 undiagnosed"), std::string::npos) << r.reason;
}

TEST(Diagnosis, AOnePixelShiftOfAnObjectsEdgeIsEdgeOnly) {
    const Frame f;
    Image test = f.test(true);
    const Rect column = {28, 8, 28, 22};  // the caster one column wider
    fillColour(test, column, Frame::kCaster);
    fill(test, aov::kObjectId, column, 2);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Edge, 15)) << counts(r);
    EXPECT_EQ(r.status, Status::Warn) << r.reason;  // within the edge budget
}

TEST(Diagnosis, AOnePixelShiftOfAShadowsEdgeIsEdgeOnly) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {40, 40, 40, 55}, scaled(Frame::kLit, 0.5f));  // the shadow one wider
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Edge, 16)) << counts(r);
}

/// A texel of 1.2 times the lit colour on the receiver at `r` (x 40.. lies just right of the
/// shadow's edge at x 39), in both images, and the test's shadow one pixel wider there: shadowed
/// (half the texel), `shadow` 1, two layers, as a rasterizer writes its AOVs.
Image shadowOutlineOff(const Frame& f, Image& ref, const Rect& r) {
    fillColour(ref, r, scaled(Frame::kLit, 1.2f));
    Image test = f.test(true);
    fillColour(test, r, scaled(Frame::kLit, 0.6f));
    fill(test, aov::kShadow, r, 1);
    fill(test, aov::kShadowLayers, r, 2);
    return test;
}

TEST(Diagnosis, AShadowOutlineAPixelOffOnATexelIsEdgeByTheTestsShadow) {
    // The shadowed texel occurs nowhere in the reference, so the two-way search misses it;
    // the test's shadow, taken by the reference one pixel left, tells the outline moved.
    const Frame f;
    Image ref = f.ref;
    const Rect pixel = {40, 47, 40, 47};
    const Image test = shadowOutlineOff(f, ref, pixel);
    const CompareResult r = compare(ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Edge, 1)) << counts(r);
    // Without the test's shadow nothing says the outline moved: one layer on a lit receiver.
    Image screenshot = f.test(false);
    fillColour(screenshot, pixel, scaled(Frame::kLit, 0.6f));
    const CompareResult fromColour = compare(ref, screenshot, {});
    EXPECT_TRUE(onlyClass(fromColour, ArtifactClass::FalseShadow, 1)) << counts(fromColour);
}

TEST(Diagnosis, AShadowTooWideByAnAreaIsNoOutlineEvenWithTheTestsShadow) {
    const Frame f;
    Image ref = f.ref;
    const Rect area = {40, 44, 43, 47};  // beside the shadow's edge, 4 × 4
    const Image test = shadowOutlineOff(f, ref, area);
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(count(r, ArtifactClass::Edge), 0u) << counts(r);
    EXPECT_EQ(r.metrics.pixelsOverFail, std::size_t(area.area()));
    EXPECT_EQ(r.status, Status::Fail);
}

TEST(Diagnosis, AMissingEdgeIsNotEdge) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, Frame::kCasterRect, Frame::kSky);  // the caster is gone
    fill(test, aov::kObjectId, Frame::kCasterRect, 0);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_EQ(count(r, ArtifactClass::Edge), 0u) << counts(r);
    EXPECT_EQ(r.metrics.pixelsOverFail, std::size_t(Frame::kCasterRect.area()));
    EXPECT_EQ(r.status, Status::Fail);
}

/// Texture detail finer than a pixel on the receiver's lit strip x 0..59, y 57..63: a checker
/// of the lit colour and 0.7 times it.
void checker(Image& image) {
    for (int y = 57; y <= 63; ++y)
        for (int x = 0; x <= 59; ++x)
            if ((x + y) % 2) fillColour(image, {x, y, x, y}, scaled(Frame::kLit, 0.7f));
}

TEST(Diagnosis, ScatteredPixelsWithinTheTexturesRangeAreEdgeAtFourSubpixelBits) {
    const Frame f;
    Image ref = f.ref, test = f.test(true);
    checker(ref);
    checker(test);
    // Three isolated pixels show a value between the checker's two: a texel sampled 1/32 px off.
    for (const int x : {20, 30, 40}) fillColour(test, {x, 60, x, 60}, scaled(Frame::kLit, 0.85f));
    EXPECT_TRUE(onlyClass(compare(ref, test, {}), ArtifactClass::Edge, 3));
    // At 8 bits the position error is 16 times smaller, and so is the envelope.
    CompareConfig precise;
    precise.subpixelBits = 8;
    const CompareResult r = compare(ref, test, precise);
    EXPECT_EQ(count(r, ArtifactClass::Edge), 0u) << counts(r);
    // Outside the range (darker than both) it is no position error.
    Image dark = test;
    for (const int x : {20, 30, 40}) fillColour(dark, {x, 60, x, 60}, scaled(Frame::kLit, 0.3f));
    EXPECT_EQ(count(compare(ref, dark, {}), ArtifactClass::Edge), 0u);
}

TEST(Diagnosis, WithoutASettingTheTestsDeclaredSubpixelBitsAreTaken) {
    // The pixels of the test above, in a test that declares 8 bits: the envelope is the one of
    // 8 bits unless a setting says otherwise.
    const Frame f;
    Image ref = f.ref, test = f.test(true);
    checker(ref);
    checker(test);
    for (const int x : {20, 30, 40}) fillColour(test, {x, 60, x, 60}, scaled(Frame::kLit, 0.85f));
    test.metadata()[aov::kMetaSubpixelBits] = "8";
    const CompareResult declared = compare(ref, test, {});
    EXPECT_EQ(declared.subpixelBits, 8);
    EXPECT_EQ(count(declared, ArtifactClass::Edge), 0u) << counts(declared);
    CompareConfig coarse;
    coarse.subpixelBits = 4;
    const CompareResult set = compare(ref, test, coarse);
    EXPECT_EQ(set.subpixelBits, 4);
    EXPECT_TRUE(onlyClass(set, ArtifactClass::Edge, 3)) << counts(set);
    test.metadata().erase(aov::kMetaSubpixelBits);
    EXPECT_EQ(compare(ref, test, {}).subpixelBits, kDefaultSubpixelBits);
    for (const char* bad : {"", "x", "-1", "17", "4.5", "004"}) {
        test.metadata()[aov::kMetaSubpixelBits] = bad;
        EXPECT_THROW(compare(ref, test, {}), Error) << bad;
    }
}

TEST(Diagnosis, AnAreaWithinTheTexturesRangeIsNoPositionError) {
    const Frame f;
    Image ref = f.ref, test = f.test(true);
    checker(ref);
    checker(test);
    fillColour(test, {20, 58, 23, 61}, scaled(Frame::kLit, 0.85f));  // 16 pixels together
    const CompareResult r = compare(ref, test, {});
    EXPECT_LT(count(r, ArtifactClass::Edge), 8u) << counts(r);  // at most the block's corners
}

TEST(Diagnosis, EdgesBeyondTheEdgeBudgetFail) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {28, 8, 28, 22}, Frame::kCaster);
    CompareConfig tight;
    tight.edgeBudget = 0.1;  // 6 pixels of 6144
    EXPECT_EQ(compare(f.ref, test, tight).status, Status::Fail);
    CompareConfig noRadius;
    noRadius.edgeRadius = 0;  // nothing can be matched
    EXPECT_EQ(count(compare(f.ref, test, noRadius), ArtifactClass::Edge), 0u);
}

TEST(Diagnosis, ShadowBeyondTheReceiverIsShadowOverhang) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {62, 44, 64, 49}, scaled(Frame::kSky, 0.5f));
    fill(test, aov::kShadow, {62, 44, 64, 49}, 1);  // the test's own AOV agrees with its colour
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::ShadowOverhang, 18)) << counts(r);
    EXPECT_EQ(r.status, Status::Fail);
}

TEST(Diagnosis, ShadowWhereTheReferenceIsLitIsFalseShadow) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {44, 58, 49, 61}, scaled(Frame::kLit, 0.5f));
    fill(test, aov::kShadow, {44, 58, 49, 61}, 1);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::FalseShadow, 24)) << counts(r);
    EXPECT_EQ(r.status, Status::Fail);
}

TEST(Diagnosis, TwoLayersWhereTheReferenceIsLitAreDoubleBlendNotFalseShadow) {
    // A shadow's edge a pixel off and blended twice there: the shadow stencil failed, which
    // one layer (false_shadow) cannot show. Lit in the reference at x 44..49, y 58..61.
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {44, 58, 49, 61}, scaled(Frame::kLit, 0.25f));  // (1 − α)² · lit
    fill(test, aov::kShadow, {44, 58, 49, 61}, 1);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::DoubleBlend, 24)) << counts(r);
    EXPECT_EQ(r.diagnosis.doubleBlend.histogram, (std::map<int, std::size_t>{{2, 24}}));
}

TEST(Diagnosis, LitWhereTheReferenceIsInShadowIsMissingShadow) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {12, 52, 13, 53}, Frame::kLit);
    fill(test, aov::kShadow, {12, 52, 13, 53}, 0);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::MissingShadow, 4)) << counts(r);
    // 4 pixels of 6144 are within the 0.1 % budget (6 pixels) of the classes without their own.
    EXPECT_EQ(r.status, Status::Warn) << r.reason;
}

TEST(Diagnosis, InsideAMirrorTheSameReceiverGetsTheShadowClasses) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {73, 43, 76, 46}, scaled(Frame::kMirrorLit, 0.25f));
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::DoubleBlend, 16)) << counts(r);
}

TEST(Diagnosis, InsideAMirrorTheTestsShadowLayersTellABlendTheMirrorsOwnSurfaceHides) {
    // A mirror pixel adds (1 − reflectance) of the mirror's own surface to the reflection, so a
    // reflected shadow blended twice is darker by less than 1 − alpha: no whole k in colour.
    const Frame f;
    Image ref = f.ref, test = f.test(true);
    const Rect patch = {73, 43, 76, 46};
    const Rgb glass = {0.06f, 0.065f, 0.07f};  // 0.1 × the glass colour
    const auto mirrorPixel = [&](float shade) {
        const Rgb r = scaled(Frame::kMirrorLit, 0.9f * shade);
        return Rgb{r[0] + glass[0], r[1] + glass[1], r[2] + glass[2]};
    };
    fillColour(ref, Frame::kMirrorShadow, mirrorPixel(0.5f));
    fillColour(test, Frame::kMirrorShadow, mirrorPixel(0.5f));
    fillColour(test, patch, mirrorPixel(0.25f));
    const CompareResult r = compare(ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::DoubleBlend, 16)) << counts(r);
    EXPECT_EQ(r.diagnosis.doubleBlend.fromShadowLayers, 16u);
}

TEST(Diagnosis, InsideAMirrorAScreenshotsDilutedDarkeningOfAShadowIsDoubleBlendOfUnknownK) {
    // The same pixels without the test's AOVs: darker than the reference by less than 1 − alpha
    // (here 0.155 / 0.245 of its luminance, computed from the colours below) is a reflected
    // shadow blended again; darker than (1 − alpha)² (0.2 of it) no reflected blend can be.
    const Frame f;
    Image ref = f.ref, test = f.test(false);
    const Rect diluted = {73, 43, 76, 46}, tooDark = {78, 43, 81, 46};
    const Rgb glass = {0.06f, 0.065f, 0.07f};
    const auto mirrorPixel = [&](float shade) {
        const Rgb r = scaled(Frame::kMirrorLit, 0.9f * shade);
        return Rgb{r[0] + glass[0], r[1] + glass[1], r[2] + glass[2]};
    };
    fillColour(ref, Frame::kMirrorShadow, mirrorPixel(0.5f));
    fillColour(test, Frame::kMirrorShadow, mirrorPixel(0.5f));
    fillColour(test, diluted, mirrorPixel(0.25f));
    fillColour(test, tooDark, scaled(mirrorPixel(0.5f), 0.2f));
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(r.diagnosis.of(ArtifactClass::DoubleBlend).pixels, 16u) << counts(r);
    EXPECT_EQ(r.diagnosis.of(ArtifactClass::ReflectionMismatch).pixels, 16u) << counts(r);
    EXPECT_TRUE(r.diagnosis.doubleBlend.histogram.empty());  // k unknown
    EXPECT_EQ(r.status, Status::Fail);
}

TEST(Diagnosis, InsideAMirrorALoneDilutedDarkerPixelOfAScreenshotIsNotDoubleBlend) {
    // The diluted darkening of the test above, on one pixel and on a line of three: speckle,
    // without kCoherentNeighbours (3) failing neighbours alike, stays reflection_mismatch; the
    // 4 × 4 patch above, whose corners have three, is double_blend.
    const Frame f;
    Image ref = f.ref, test = f.test(false);
    const Rect lone = {72, 42, 72, 42}, line = {76, 48, 78, 48};
    const Rgb glass = {0.06f, 0.065f, 0.07f};
    const auto mirrorPixel = [&](float shade) {
        const Rgb r = scaled(Frame::kMirrorLit, 0.9f * shade);
        return Rgb{r[0] + glass[0], r[1] + glass[1], r[2] + glass[2]};
    };
    fillColour(ref, Frame::kMirrorShadow, mirrorPixel(0.5f));
    fillColour(test, Frame::kMirrorShadow, mirrorPixel(0.5f));
    fillColour(test, lone, mirrorPixel(0.25f));
    fillColour(test, line, mirrorPixel(0.25f));
    const CompareResult r = compare(ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::ReflectionMismatch, lone.area() + line.area()))
        << counts(r);
}

TEST(Diagnosis, InsideAWhollyWrongReflectionADarkerShadowIsNoDoubleBlend) {
    // The whole reflected receiver darker (0.3 of its lit colour, as a mirror that shows its
    // own surface instead of the reflection): its lit pixels fail, so the shadow's pixels,
    // darker within (1 − alpha)² too, are part of the wrong reflection.
    const Frame f;
    Image test = f.test(false);
    fillColour(test, Frame::kMirrorBottom, scaled(Frame::kMirrorLit, 0.3f));
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::ReflectionMismatch, Frame::kMirrorBottom.area()))
        << counts(r);
}

TEST(Diagnosis, InsideAMirrorAnotherObjectIsReflectionMismatch) {
    const Frame f;
    Image test = f.test(true);
    const Rect other = {84, 30, 87, 33};
    fillColour(test, other, Frame::kMirrorCaster);
    fill(test, aov::kObjectId, other, 2);
    fill(test, aov::kReceiver, other, 0);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::ReflectionMismatch, 16)) << counts(r);
}

TEST(Diagnosis, InsideAMirrorADarkenedReceiverOfAnotherIdIsReflectionMismatch) {
    // Shadow-like darkening, but the test shows another receiver: not a shadow class.
    const Frame f;
    Image test = f.test(true);
    const Rect patch = {73, 43, 76, 46};
    fillColour(test, patch, scaled(Frame::kMirrorLit, 0.25f));
    fill(test, aov::kObjectId, patch, 5);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::ReflectionMismatch, 16)) << counts(r);
}

TEST(Diagnosis, InsideAMirrorTheSameObjectWronglyShadedIsReflectionMismatch) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {70, 10, 73, 13}, {0.1f, 0.6f, 0.1f});  // objectId still 2
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::ReflectionMismatch, 16)) << counts(r);
}

TEST(Diagnosis, InsideAMirrorAScreenshotsWrongPixelIsReflectionMismatchNotUndiagnosed) {
    // Without the test's objectId: every class a mirror pixel can have but the shadow classes
    // has a budget, and colour shows no shadow factor here (green on a red reflection).
    const Frame f;
    Image test = f.test(false);
    fillColour(test, {70, 10, 73, 13}, {0.1f, 0.6f, 0.1f});
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::ReflectionMismatch, 16)) << counts(r);
    EXPECT_EQ(r.diagnosis.undiagnosedPixels, 0u);
    CompareConfig generous;
    generous.failPercent = 1.0;  // 61 pixels of 6144
    EXPECT_EQ(compare(f.ref, test, generous).status, Status::Warn);
}

TEST(Diagnosis, InsideAMirrorAScreenshotsDoubledReflectedShadowIsDoubleBlendByColour) {
    const Frame f;
    Image test = f.test(false);
    fillColour(test, Frame::kMirrorShadow, scaled(Frame::kMirrorLit, 0.25f));
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::DoubleBlend, Frame::kMirrorShadow.area())) << counts(r);
}

TEST(Diagnosis, WithoutAMirrorInViewMirrorLeakCannotOccurAndStrayPixelsHaveABudget) {
    const Frame f;
    Image ref = f.ref, test = f.test(false);
    Image bare(ref.width(), ref.height());  // no virtual channels, and the mirror painted sky
    for (const std::string& name : ref.channelNames())
        if (!name.starts_with("virtual")) {
            const std::size_t c = bare.addChannel(name);
            std::copy(ref.channel(name).begin(), ref.channel(name).end(), bare.channel(c).begin());
        }
    bare.metadata() = ref.metadata();
    for (Image* im : {&bare, &test}) fillColour(*im, Frame::kMirror, Frame::kSky);
    fill(bare, aov::kMirror, Frame::kMirror, 0);
    fill(bare, aov::kObjectId, Frame::kMirror, 0);
    fill(bare, aov::kReceiver, Frame::kMirror, 0);
    fill(bare, aov::kShadow, Frame::kMirror, 0);
    fill(bare, aov::kZ, Frame::kMirror, std::numeric_limits<float>::infinity());
    fillColour(test, {40, 4, 42, 5}, {0.9f, 0.9f, 0.1f});  // six stray pixels in the sky
    const CompareResult r = compare(bare, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Other, 6)) << counts(r);
    EXPECT_EQ(r.diagnosis.undiagnosedPixels, 0u);
    for (const NotDiagnosable& n : r.diagnosis.notDiagnosable)
        EXPECT_NE(n.cls, ArtifactClass::MirrorLeak);
    ASSERT_EQ(r.diagnosis.impossible.size(), 1u);
    EXPECT_EQ(r.diagnosis.impossible[0].cls, ArtifactClass::MirrorLeak);
    EXPECT_EQ(r.status, Status::Warn) << r.reason;  // 6 pixels, within 0.1 % of 6144
}

TEST(Diagnosis, InASceneWithoutAShadowTheShadowClassesCannotOccurAndDarkerPixelsHaveABudget) {
    // Six sky pixels of a screenshot darker by half: with the shadow alpha unknown they could
    // be shadow_overhang, undiagnosed; where the reference says the scene has no shadow they
    // are other, within the budget.
    const Frame f;
    Image test = f.test(false);
    test.metadata().clear();  // a screenshot: unknown provenance
    fillColour(test, {40, 4, 42, 5}, scaled(Frame::kSky, 0.5f));
    Image unknown = f.ref, shadowless = f.ref;
    unknown.metadata().erase(aov::kMetaShadowAlpha);
    shadowless.metadata()[aov::kMetaShadowAlpha] = aov::kNoShadow;
    const CompareResult u = compare(unknown, test, {});
    EXPECT_EQ(u.diagnosis.undiagnosedPixels, 6u) << counts(u);
    EXPECT_EQ(u.status, Status::Fail);
    const CompareResult r = compare(shadowless, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Other, 6)) << counts(r);
    EXPECT_EQ(r.diagnosis.undiagnosedPixels, 0u);
    EXPECT_TRUE(r.diagnosis.notDiagnosable.empty());
    std::size_t impossibleShadowClasses = 0;
    for (const NotDiagnosable& n : r.diagnosis.impossible)
        impossibleShadowClasses += n.cls != ArtifactClass::MirrorLeak;
    EXPECT_EQ(impossibleShadowClasses, 4u);
    EXPECT_EQ(r.status, Status::Warn) << r.reason;
}

TEST(Diagnosis, APixelTheTestSaysIsUnshadowedIsNoShadowClass) {
    const Frame f;
    Image test = f.test(true);
    const Rect sky = {20, 26, 27, 29};  // off the receiver, darkened like one shadow layer
    fillColour(test, sky, scaled(Frame::kSky, 0.5f));
    Image shadowed = test;
    fill(shadowed, aov::kShadow, sky, 1);
    EXPECT_TRUE(onlyClass(compare(f.ref, shadowed, {}), ArtifactClass::ShadowOverhang, 32));
    const CompareResult r = compare(f.ref, test, {});  // the test's shadow says 0 there
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Other, 32)) << counts(r);
    // Lit where the test says it drew its shadow: not a missing shadow either.
    Image lit = f.test(true);
    fillColour(lit, {12, 44, 19, 47}, Frame::kLit);
    const CompareResult m = compare(f.ref, lit, {});
    EXPECT_TRUE(onlyClass(m, ArtifactClass::Other, 32)) << counts(m);
}

TEST(Diagnosis, WhereTheTestShowsAnotherSurfaceNoShadowClassApplies) {
    const Frame f;
    Image test = f.test(true);
    const Rect sky = {20, 26, 27, 29};
    fillColour(test, sky, scaled(Frame::kSky, 0.5f));
    fill(test, aov::kShadow, sky, 1);
    fill(test, aov::kObjectId, sky, 2);  // the test says the caster is drawn there
    EXPECT_TRUE(onlyClass(compare(f.ref, test, {}), ArtifactClass::Other, 32));
    Image receiver = f.test(true);
    fillColour(receiver, sky, scaled(Frame::kSky, 0.5f));
    fill(receiver, aov::kShadow, sky, 1);
    fill(receiver, aov::kReceiver, sky, 1);  // a receiver's outline a little off
    EXPECT_TRUE(onlyClass(compare(f.ref, receiver, {}), ArtifactClass::Other, 32));
    Image mirror = f.test(true);
    fillColour(mirror, {90, 6, 91, 57}, Frame::kMirrorCaster);
    fill(mirror, aov::kMirror, {90, 6, 91, 57}, 1);  // the mirror two columns wider
    const CompareResult r = compare(f.ref, mirror, {});
    EXPECT_EQ(count(r, ArtifactClass::MirrorLeak), 0u) << counts(r);
}

TEST(Diagnosis, AReflectedShadowBeyondTheMirrorIsMirrorLeak) {
    // A screenshot with the mirror stencil off: the reflected caster leaks at the virtual
    // image's place, and the reflection's shadow, drawn beside it on the lit receiver, darkens
    // it like one layer. Both are reflected content outside the mirror.
    const Frame f;
    Image ref = f.ref;
    const std::size_t vr = *ref.findChannel(aov::virtualChannel(3, 'R'));
    const Rect leak = {44, 30, 51, 37}, shadow = {44, 38, 51, 41};
    for (int y = leak.y0; y <= leak.y1; ++y)
        for (int x = leak.x0; x <= leak.x1; ++x)
            for (std::size_t c = 0; c < 3; ++c) ref.at(vr + c, x, y) = Frame::kMirrorCaster[c];
    Image test = f.test(false);
    fillColour(test, leak, Frame::kMirrorCaster);
    fillColour(test, shadow, scaled(Frame::kLit, 0.5f));
    const CompareResult r = compare(ref, test, {});
    EXPECT_EQ(count(r, ArtifactClass::MirrorLeak), std::size_t(leak.area() + shadow.area()))
        << counts(r);
    EXPECT_EQ(count(r, ArtifactClass::FalseShadow), 0u) << counts(r);
    // Apart from any leak it stays a false shadow.
    Image alone = f.test(false);
    fillColour(alone, shadow, scaled(Frame::kLit, 0.5f));
    EXPECT_TRUE(onlyClass(compare(ref, alone, {}), ArtifactClass::FalseShadow, 32));
}

TEST(Diagnosis, NonfiniteComesBeforeEveryOtherClass) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {16, 44, 23, 49}, scaled(Frame::kLit, 0.25f));
    test.at(1, 18, 45) = std::numeric_limits<float>::quiet_NaN();
    test.at(0, 28, 10) = std::numeric_limits<float>::infinity();  // on the shifted edge
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_EQ(count(r, ArtifactClass::Nonfinite), 2u) << counts(r);
    EXPECT_EQ(count(r, ArtifactClass::DoubleBlend), 47u) << counts(r);
}

TEST(Diagnosis, EdgeComesBeforeMirrorLeak) {
    // A test pixel beside the caster's edge that the test marks as reflected, but whose colour
    // is the caster's, one pixel over: a shifted edge, whatever bounces says.
    const Frame f;
    Image test = f.test(true);
    const Rect column = {28, 8, 28, 22};
    fillColour(test, column, Frame::kCaster);
    fill(test, aov::kBounces, column, 1);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Edge, 15)) << counts(r);
}

TEST(Diagnosis, OtherDifferencesWithinTheBudgetWarnAndBeyondItFail) {
    const Frame f;
    Image test = f.test(true);
    fillColour(test, {44, 34, 45, 35}, {0.3f, 0.5f, 0.6f});  // 4 pixels: other
    EXPECT_EQ(compare(f.ref, test, {}).status, Status::Warn);
    fillColour(test, {44, 34, 51, 39}, {0.3f, 0.5f, 0.6f});  // 48 pixels: 0.78 %
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_EQ(r.status, Status::Fail);
    // Only other has pixels, so the reason names only other.
    EXPECT_NE(r.reason.find("48 other, over the shared budget of 6 (0.1 %)"), std::string::npos)
        << r.reason;
    EXPECT_EQ(r.reason.find("reflection_mismatch"), std::string::npos) << r.reason;
    EXPECT_EQ(r.reason.find("missing_shadow"), std::string::npos) << r.reason;
    CompareConfig generous;
    generous.failPercent = 1.0;
    EXPECT_EQ(compare(f.ref, test, generous).status, Status::Warn);
}

TEST(Diagnosis, AlphaOutsideZeroToOneIsNotUsedForK) {
    const Frame f;
    Image ref = f.ref, test = f.test(true);
    ref.metadata()[aov::kMetaShadowAlpha] = "1";
    test.metadata()[aov::kMetaShadowAlpha] = "1";
    fillColour(test, {16, 44, 23, 49}, scaled(Frame::kLit, 0.25f));
    const CompareResult r = compare(ref, test, {});
    EXPECT_FALSE(r.diagnosis.doubleBlend.kEstimated);
    EXPECT_NE(r.diagnosis.doubleBlend.note.find("not in (0, 1)"), std::string::npos);
    // k then comes from the test's shadowLayers, which says 2 in the shadow.
    EXPECT_EQ(count(r, ArtifactClass::DoubleBlend), 48u) << counts(r);
    EXPECT_EQ(r.diagnosis.doubleBlend.fromShadowLayers, 48u);
}

/// A 16 × 16 receiver too dark to read a shadow factor from (linear luminance < 0.01), all in
/// shadow but for the top rows.
struct DarkFrame {
    Image ref = make(true);
    static Image make(bool aovs) {
        Image im(16, 16, {0.008f, 0.008f, 0.008f});
        if (aovs) {
            for (const char* name : {aov::kMirror, aov::kBounces, aov::kObjectId, aov::kReceiver,
                                     aov::kShadow, aov::kShadowLayers, aov::kZ})
                im.addChannel(name);
            fill(im, aov::kObjectId, {0, 0, 15, 15}, 1);
            fill(im, aov::kReceiver, {0, 0, 15, 15}, 1);
            fill(im, aov::kZ, {0, 0, 15, 15}, 4);
            fill(im, aov::kShadow, {0, 6, 15, 15}, 1);
            fill(im, aov::kShadowLayers, {0, 6, 15, 15}, 1);
        }
        fillColour(im, {0, 6, 15, 15}, {0.004f, 0.004f, 0.004f});
        im.metadata() = testing::renderMetadata("raytrace");
        if (aovs) im.metadata()[aov::kMetaLayers] = "on";
        return im;
    }
};

TEST(Diagnosis, WhereTheSignalIsWeakKComesFromTheTestsShadowLayers) {
    DarkFrame f;
    Image test = DarkFrame::make(true);
    const Rect twice = {4, 10, 9, 13};
    fillColour(test, twice, {0.0005f, 0.0005f, 0.0005f});
    fill(test, aov::kShadowLayers, twice, 2);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::DoubleBlend, 24)) << counts(r);
    EXPECT_EQ(r.diagnosis.doubleBlend.fromShadowLayers, 24u);
}

TEST(Diagnosis, WhereTheSignalIsWeakTwoTestLayersOnALitPixelAreDoubleBlend) {
    DarkFrame f;
    Image test = DarkFrame::make(true);
    const Rect twice = {4, 1, 9, 4};  // lit in the reference
    fillColour(test, twice, {0.002f, 0.002f, 0.002f});
    fill(test, aov::kShadow, twice, 1);
    fill(test, aov::kShadowLayers, twice, 2);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::DoubleBlend, 24)) << counts(r);
    EXPECT_EQ(r.diagnosis.doubleBlend.fromShadowLayers, 24u);
}

TEST(Diagnosis, WhereTheSignalIsWeakTheTestsShadowTellsFalseAndMissingShadows) {
    DarkFrame f;
    Image test = DarkFrame::make(true);
    fillColour(test, {4, 1, 7, 2}, {0.0005f, 0.0005f, 0.0005f});  // lit in the reference
    fill(test, aov::kShadow, {4, 1, 7, 2}, 1);
    fillColour(test, {4, 11, 7, 12}, {0.03f, 0.03f, 0.03f});  // shadowed in the reference
    fill(test, aov::kShadow, {4, 11, 7, 12}, 0);
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_EQ(count(r, ArtifactClass::FalseShadow), 8u) << counts(r);
    EXPECT_EQ(count(r, ArtifactClass::MissingShadow), 8u) << counts(r);
}

TEST(Diagnosis, WhereTheSignalIsWeakAScreenshotIsJudgedWithinItsEightBitPrecision) {
    // 0.0005 is sRGB 1.65/255: any value of its 8-bit step is 0.008 · 0.5^k for k in 3.6..4.5,
    // so four extra layers on a lit receiver: double_blend.
    DarkFrame f;
    Image test = DarkFrame::make(false);
    fillColour(test, {4, 1, 7, 2}, {0.0005f, 0.0005f, 0.0005f});
    const CompareResult r = compare(f.ref, test, {});
    EXPECT_TRUE(onlyClass(r, ArtifactClass::DoubleBlend, 8)) << counts(r);
    EXPECT_EQ(r.diagnosis.doubleBlend.histogram, (std::map<int, std::size_t>{{4, 8}}));
    // 0.0028 is 0.35 times the reference, even at the ends of its step: no whole layer count,
    // so no shadow class, and `other` with the budget.
    Image odd = DarkFrame::make(false);
    fillColour(odd, {4, 1, 7, 2}, {0.0028f, 0.0028f, 0.0028f});
    const CompareResult o = compare(f.ref, odd, {});
    EXPECT_TRUE(onlyClass(o, ArtifactClass::Other, 8)) << counts(o);
    EXPECT_EQ(o.diagnosis.undiagnosedPixels, 0u);
}

TEST(Diagnosis, WhereEvenEightBitPrecisionCannotTellAScreenshotIsUndiagnosed) {
    // A lit receiver at 0.0003 shown black: half a step (0.00015) is one layer, black any
    // number: false_shadow or double_blend, which colour cannot tell.
    DarkFrame f;
    Image ref = f.ref;
    fillColour(ref, {0, 0, 15, 5}, {0.0003f, 0.0003f, 0.0003f});
    Image test = DarkFrame::make(false);
    fillColour(test, {0, 0, 15, 5}, {0.0003f, 0.0003f, 0.0003f});
    fillColour(test, {4, 1, 7, 2}, {0.0f, 0.0f, 0.0f});
    CompareConfig linear;
    linear.space = Space::Linear;  // in sRGB 0.0003 to 0 is under the fail threshold
    linear.failThreshold = 0.05;
    const CompareResult r = compare(ref, test, linear);
    EXPECT_TRUE(onlyClass(r, ArtifactClass::Other, 8)) << counts(r);
    EXPECT_EQ(r.diagnosis.undiagnosedPixels, 8u);
    EXPECT_EQ(r.status, Status::Fail);
}

TEST(Diagnosis, LayerReportCountsReceiverPixelsWithSeveralLayersInEach) {
    const Frame f;
    Image test = f.test(true);
    const std::size_t stencil = test.addChannel(aov::kStencil);
    for (int y = Frame::kReceiver.y0; y <= Frame::kReceiver.y1; ++y)
        for (int x = Frame::kReceiver.x0; x <= Frame::kReceiver.x1; ++x)
            test.at(stencil, x, y) = 1 << 3;              // receiver id 1
    fill(test, aov::kShadowLayers, {20, 45, 22, 47}, 1);  // 9 pixels the test counts once
    const CompareResult r = compare(f.ref, test, {});
    ASSERT_TRUE(r.diagnosis.layers);
    EXPECT_EQ(r.diagnosis.layers->receiverPixels, std::size_t(Frame::kReceiver.area()));
    EXPECT_EQ(r.diagnosis.layers->referenceMultiple, std::size_t(Frame::kShadow.area()));
    EXPECT_EQ(r.diagnosis.layers->testMultiple, std::size_t(Frame::kShadow.area()) - 9);
    EXPECT_EQ(r.diagnosis.layers->disagree, 9u);
    ASSERT_TRUE(r.diagnosis.layers->disagreeBox);
    EXPECT_EQ(r.diagnosis.layers->disagreeBox->x0, 20);
    EXPECT_EQ(r.diagnosis.layers->disagreeBox->y1, 47);
}

TEST(Diagnosis, SameClassesForOneAndThreeThreads) {
    const Frame f;
    Image test = f.test(false);
    fillColour(test, {32, 10, 39, 17}, Frame::kMirrorCaster);
    fillColour(test, {16, 44, 23, 49}, scaled(Frame::kLit, 0.25f));
    fillColour(test, {28, 8, 28, 22}, Frame::kCaster);
    CompareConfig one, three;
    one.threads = 1;
    three.threads = 3;
    one.keepClassMap = three.keepClassMap = true;
    const CompareResult a = compare(f.ref, test, one), b = compare(f.ref, test, three);
    EXPECT_EQ(a.classMap, b.classMap);
    for (int c = 0; c < kClassCount; ++c)
        EXPECT_EQ(a.diagnosis.classes[std::size_t(c)].pixels,
                  b.diagnosis.classes[std::size_t(c)].pixels);
}

/// A diagnosed result of 100 × 100 pixels with `pixels` in each class.
CompareResult diagnosedWith(std::initializer_list<std::pair<ArtifactClass, std::size_t>> pixels) {
    CompareResult r;
    r.metrics.pixels = 10000;
    r.diagnosis.ran = true;
    for (int k = 1; k <= kClassCount; ++k) r.diagnosis.classes[k - 1].cls = ArtifactClass(k);
    for (const auto& [cls, n] : pixels) r.diagnosis.classes[std::size_t(cls) - 1].pixels = n;
    return r;
}

TEST(Diagnosis, FailingClassesAreThoseOverTheirOwnBudget) {
    // 10000 pixels: the edge budget 0.5 % is 50 pixels, the fail percentage 0.1 % is 10.
    const CompareConfig config;
    const CompareResult r = diagnosedWith({{ArtifactClass::MirrorLeak, 1},
                                           {ArtifactClass::Edge, 50},
                                           {ArtifactClass::ReflectionMismatch, 11},
                                           {ArtifactClass::MissingShadow, 10},
                                           {ArtifactClass::Other, 10}});
    EXPECT_EQ(
        failingClasses(r, config),
        (std::vector<ArtifactClass>{ArtifactClass::MirrorLeak, ArtifactClass::ReflectionMismatch}));

    const CompareResult edges = diagnosedWith({{ArtifactClass::Edge, 51}});
    EXPECT_EQ(failingClasses(edges, config), std::vector<ArtifactClass>{ArtifactClass::Edge});

    // Each of the shared-budget classes alone within 10 pixels, together over: the verdict
    // fails but no class does on its own.
    CompareConfig loose;
    loose.failPercent = 1.0;  // 100 pixels
    const CompareResult shared =
        diagnosedWith({{ArtifactClass::ReflectionMismatch, 60}, {ArtifactClass::Other, 60}});
    EXPECT_EQ(failingClasses(shared, loose), std::vector<ArtifactClass>{});
}

TEST(Diagnosis, UndiagnosedOtherPixelsFailWithoutABudget) {
    CompareResult r = diagnosedWith({{ArtifactClass::Other, 3}});
    r.diagnosis.undiagnosedPixels = 1;
    EXPECT_EQ(failingClasses(r, {}), std::vector<ArtifactClass>{ArtifactClass::Other});
    CompareResult noDiagnosis;
    noDiagnosis.metrics.pixels = 100;
    EXPECT_EQ(failingClasses(noDiagnosis, {}), std::vector<ArtifactClass>{});
}

}  // namespace
/// A result whose diagnosis found `rm` reflection_mismatch, `ms` missing_shadow and `other`
/// other pixels, `undiagnosed` of them undiagnosed (counted as other).
CompareResult sharedResult(std::size_t rm, std::size_t ms, std::size_t other,
                           std::size_t undiagnosed) {
    CompareResult r;
    r.diagnosis.ran = true;
    for (int k = 1; k <= kClassCount; ++k) r.diagnosis.classes[k - 1].cls = ArtifactClass(k);
    r.diagnosis.classes[int(ArtifactClass::ReflectionMismatch) - 1].pixels = rm;
    r.diagnosis.classes[int(ArtifactClass::MissingShadow) - 1].pixels = ms;
    r.diagnosis.classes[int(ArtifactClass::Other) - 1].pixels = other;
    r.diagnosis.undiagnosedPixels = undiagnosed;
    return r;
}

TEST(Verdict, TheSharedBudgetNamesOnlyItsClassesWithPixels) {
    EXPECT_EQ(sharedBudgetWords(sharedResult(40, 0, 0, 0)), "reflection_mismatch");
    EXPECT_EQ(sharedBudgetWords(sharedResult(40, 0, 10, 2)),
              "reflection_mismatch (40) and other (8)");
    EXPECT_EQ(sharedBudgetWords(sharedResult(3, 2, 1, 0)),
              "reflection_mismatch (3), missing_shadow (2) and other (1)");
    // Other's pixels all undiagnosed: they have no part in the shared budget.
    EXPECT_EQ(sharedBudgetWords(sharedResult(0, 7, 5, 5)), "missing_shadow");
    EXPECT_EQ(sharedBudgetClasses(sharedResult(0, 7, 5, 5)).size(), 1u);
    EXPECT_TRUE(sharedBudgetClasses(CompareResult{}).empty());
}

TEST(Verdict, PixelCountsAreSingularForOne) {
    EXPECT_EQ(pixelCount(0), "0 pixels");
    EXPECT_EQ(pixelCount(1), "1 pixel");
    EXPECT_EQ(pixelCount(2), "2 pixels");
}

}  // namespace stencilref::compare
