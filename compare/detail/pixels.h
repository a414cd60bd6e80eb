#pragma once
// Private to compare/: how one pixel's compared values are read, encoded and measured, and the
// row-parallel loop every pass uses. Shared by the metrics, the diagnosis, the hints and the maps,
// so that a pixel's error is computed one way only.

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <OpenImageIO/color.h>
#include <OpenImageIO/simd.h>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/image.h"

namespace stencilref::compare::detail {

namespace simd = OIIO::simd;

/// The colour channels of one image that are compared, one per SIMD lane: R, G, B in lanes
/// 0..2, A in lane 3 when compared. Unused lanes read 0.
struct ColourPlanes {
    const float* lane[4] = {nullptr, nullptr, nullptr, nullptr};
    int count = 3;

    /// The compared values of pixel `i` (row-major), linear as stored.
    simd::vfloat4 load(std::size_t i) const {
        return simd::vfloat4(lane[0][i], lane[1][i], lane[2][i], count > 3 ? lane[3][i] : 0.0f);
    }
};

/// The compared colour planes of `image`.
inline ColourPlanes colourPlanes(const Image& image, bool alpha) {
    ColourPlanes p;
    p.count = alpha ? 4 : 3;
    for (int c = 0; c < p.count; ++c) p.lane[c] = image.channel(std::size_t(c)).data();
    return p;
}

/// What a display shows of linear values: clamped to [0, 1], as every 8-bit encoder does, then
/// through OpenImageIO's vectorised sRGB transfer function (within 1e-5 of the exact curve). An
/// over-bright reference thus agrees with the PNG screenshot of the same frame.
inline simd::vfloat4 displaySrgb(const simd::vfloat4& linear) {
    return OIIO::linear_to_sRGB(
        simd::min(simd::max(linear, simd::vfloat4::Zero()), simd::vfloat4::One()));
}

/// Turns stored linear values into the compared space: R, G, B as a display shows them
/// (displaySrgb) when comparing in sRGB, A always raw (coverage is not colour).
class Encoder {
public:
    explicit Encoder(Space space) : m_srgb(space == Space::Srgb) {}

    simd::vfloat4 encode(const simd::vfloat4& linear) const {
        if (!m_srgb) return linear;
        const simd::vbool4 colourLane(true, true, true, false);
        return simd::select(colourLane, displaySrgb(linear), linear);
    }
    /// Four pixels' values of compared channel `c` (0..3 = R, G, B, A), encoded as encode()
    /// encodes that channel.
    simd::vfloat4 encodePlane(const simd::vfloat4& values, int c) const {
        return m_srgb && c < 3 ? displaySrgb(values) : values;
    }
    bool srgb() const { return m_srgb; }

private:
    bool m_srgb;
};

/// Lanes whose value is neither NaN nor ±Inf.
inline simd::vbool4 finiteLanes(const simd::vfloat4& v) { return (v - v) == simd::vfloat4::Zero(); }

/// The largest of the first `count` lanes.
inline float maxLane(const simd::vfloat4& v, int count) {
    float m = std::max(std::max(v[0], v[1]), v[2]);
    return count > 3 ? std::max(m, v[3]) : m;
}

/// The largest |a − b| over the compared lanes of two encoded pixels.
inline float colourDistance(const simd::vfloat4& a, const simd::vfloat4& b, int count) {
    return maxLane(simd::abs(a - b), count);
}

/// Linear Rec. 709 luminance of the R, G, B lanes.
inline float luminance(const simd::vfloat4& linear) {
    return 0.2126f * linear[0] + 0.7152f * linear[1] + 0.0722f * linear[2];
}

/// A raw AOV channel compared with a tolerance, in both images.
struct ComparedAov {
    std::string name;
    const float* reference = nullptr;
    const float* test = nullptr;
    double tolerance = 0.0;
    bool depth = false;  ///< Z: +inf is the documented background, not an error
};

/// Whether `v` is an error in an AOV channel: NaN, or an infinity other than Z's +inf.
inline bool aovNonfinite(float v, bool depth) {
    if (std::isnan(v)) return true;
    return std::isinf(v) && !(depth && v > 0.0f);
}

/// |a − b| of AOV values, equal infinities differing by 0.
inline double aovDifference(float a, float b) {
    if (a == b) return 0.0;
    return std::abs(double(a) - double(b));
}

/// The per-pixel state the metrics pass leaves for the diagnosis.
enum PixelState : std::uint8_t {
    kPasses = 0,
    kFails = 1,      ///< over the fail threshold or an AOV tolerance
    kNonfinite = 2,  ///< a compared value is NaN or Inf (and so fails)
    kWarns = 4,      ///< a colour channel over the warn threshold
    kFailing = kFails | kNonfinite,
};

/// Whether `cls` fails the verdict without a budget of its own (docs/compare.md, the verdict).
bool hasNoBudget(ArtifactClass cls);

/// Runs `body(y)` for every row y in [0, height) on up to `threads` workers (0 = all cores).
/// Rows are independent, so results combined afterwards in row order do not depend on the
/// thread count.
void forEachRow(int height, int threads, const std::function<void(int)>& body);

/// Reference AOV planes the diagnosis reads (null where the image lacks the channel).
struct AovPlanes {
    const float* mirror = nullptr;
    const float* bounces = nullptr;
    const float* objectId = nullptr;
    const float* receiver = nullptr;
    const float* shadow = nullptr;
    const float* shadowLayers = nullptr;
    const float* z = nullptr;
    const float* stencil = nullptr;
};

/// The AOV planes `image` has.
AovPlanes aovPlanes(const Image& image);

/// The mirror object ids of the `virtual<id>.R/G/B` channels of `image`, ascending, each with
/// all three planes.
struct VirtualImage {
    int mirrorId = 0;
    ColourPlanes planes;
};
std::vector<VirtualImage> virtualImages(const Image& image);

/// What the metadata of the pair said (compare/metadata.cpp). Throws stencilref::Error when one
/// image's metadata contradicts itself, or the pair must be refused.
ProvenanceReport checkProvenance(const ImageInfo& reference, const ImageInfo& test,
                                 const CompareConfig& config, std::vector<std::string>& notes);

/// Inputs of the diagnosis pass (compare/diagnosis.cpp).
struct DiagnosisInput {
    const Image* reference = nullptr;
    const Image* test = nullptr;
    const CompareConfig* config = nullptr;
    ColourPlanes referenceColour, testColour;
    std::vector<ComparedAov> aovs;
    const std::uint8_t* state = nullptr;  ///< PixelState bits per pixel
    std::optional<double> shadowAlpha;
    /// The reference's metadata says its scene has no shadow (shadowAlpha "none"): no shadow
    /// class can occur.
    bool shadowless = false;
    int subpixelBits = kDefaultSubpixelBits;  ///< the precision the positional envelope assumes
};

/// Classifies every failing pixel. `classMap` receives the class of every pixel.
Diagnosis diagnose(const DiagnosisInput& input, std::vector<ArtifactClass>& classMap);

/// The AOVs a reference needs for the diagnosis.
inline constexpr std::array<const char*, 5> kDiagnosisAovs = {
    aov::kMirror, aov::kObjectId, aov::kReceiver, aov::kShadow, aov::kZ};

/// The names of the kDiagnosisAovs that `channels` lacks.
std::vector<std::string> missingDiagnosisAovs(const std::vector<std::string>& channels);

/// Yee's metric through OpenImageIO (compare/perceptual.cpp).
PerceptualResult measurePerceptual(const Image& reference, const Image& test, int threads);

}  // namespace stencilref::compare::detail
