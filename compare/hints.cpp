// Hints for engine images: a set-up mistake (a flipped image, a transfer curve applied once too
// often, textures not decoded, pixel centres half a pixel off, another field of view, another
// shadow blend) makes the test differ from the reference in a way that one correction explains.
// Each correction is tried on a grid of sample pixels, at whatever share of the image fails;
// one that leaves at most a quarter of the failing samples, out of enough failing samples to
// tell, is reported in one line. Resampling corrections (half a pixel, a scale) are judged
// only where the reference is smooth enough to be interpolated between pixel centres.

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "compare/detail/pixels.h"
#include "core/aov.h"

namespace stencilref::compare::detail {

namespace {

/// The reference's AOVs the hints read where it has them (hintsReadChannel).
constexpr std::array<const char*, 3> kHintAovs = {aov::kMirror, aov::kReceiver, aov::kShadow};

/// About this many samples judge each correction.
constexpr double kSamples = 16384.0;
/// A correction is worth a hint when it leaves at most this share of the failing samples.
constexpr double kFarBetter = 0.25;
/// A hint needs at least this many failing samples to judge by: fewer are speckle, which no
/// set-up mistake explains.
constexpr std::size_t kMinFailingSamples = 24;
/// A ratio of two quantities that agree within this (relative) is the same ratio.
constexpr double kSameRatio = 0.02;
/// Linear values below this are too quantised in 8 bits to take ratios of.
constexpr float kMinRatioSignal = 0.01f;

/// The linear colour a corrected image shows at a sample, or nullopt outside the image.
using Lookup = std::function<std::optional<simd::vfloat4>(int x, int y)>;
/// Whether a failing sample is explained by a model of the mistake (reference, test linear).
using Explains = std::function<bool(int x, int y)>;

struct Sample {
    int x, y;
    bool smooth;  ///< the reference is interpolable here (second differences within the fail)
};

class Sampler {
public:
    Sampler(const Image& reference, const Image& test, const CompareConfig& config)
        : m_width(reference.width()),
          m_height(reference.height()),
          m_ref(colourPlanes(reference, false)),
          m_test(colourPlanes(test, false)),
          m_encoder(config.space),
          m_fail(float(config.failThreshold / 255.0)) {
        const int step = std::max(1, int(std::sqrt(double(reference.pixelCount()) / kSamples)));
        for (int y = step / 2; y < m_height; y += step)
            for (int x = step / 2; x < m_width; x += step)
                m_samples.push_back({x, y, smoothAt(x, y)});
    }

    int width() const { return m_width; }
    int height() const { return m_height; }
    float fail() const { return m_fail; }

    simd::vfloat4 ref(int x, int y) const { return m_ref.load(index(x, y)); }
    simd::vfloat4 test(int x, int y) const { return m_test.load(index(x, y)); }

    bool fails(const simd::vfloat4& a, const simd::vfloat4& b) const {
        return !(colourDistance(m_encoder.encode(a), m_encoder.encode(b), 3) <= m_fail);
    }

    /// Failing samples and samples shown when the reference reads `ref` and the test `test`,
    /// among those both can show (a magnified test lacks the reference's borders); only the
    /// smooth samples when `smoothOnly`. A failing sample that `explains` accepts counts as
    /// passing.
    struct Share {
        std::size_t failing = 0, shown = 0, total = 0;
        /// The share failing; 1 when fewer than a quarter of the samples could be shown (a
        /// test magnified 2× shows a quarter of the reference).
        double value() const {
            if (4 * shown < total || shown == 0) return 1.0;
            return double(failing) / double(shown);
        }
    };
    Share share(const Lookup& ref, const Lookup& test, bool smoothOnly,
                const Explains& explains = {}, const Explains& include = {}) const {
        Share s;
        for (const Sample& p : m_samples) {
            if (smoothOnly && !p.smooth) continue;
            if (include && !include(p.x, p.y)) continue;
            ++s.total;
            const auto r = ref(p.x, p.y), t = test(p.x, p.y);
            if (!r || !t) continue;
            ++s.shown;
            if (fails(*r, *t) && !(explains && explains(p.x, p.y))) ++s.failing;
        }
        return s;
    }

private:
    std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(m_width) + x; }

    /// Whether the reference is linear enough about (x, y) to be resampled: its second
    /// differences across the pixel stay within the fail threshold in x and in y.
    bool smoothAt(int x, int y) const {
        if (x < 1 || y < 1 || x + 1 >= m_width || y + 1 >= m_height) return false;
        const auto at = [&](int px, int py) { return m_encoder.encode(ref(px, py)); };
        const simd::vfloat4 c = at(x, y);
        const simd::vfloat4 dx = at(x - 1, y) + at(x + 1, y) - 2.0f * c;
        const simd::vfloat4 dy = at(x, y - 1) + at(x, y + 1) - 2.0f * c;
        return maxLane(simd::abs(dx), 3) <= m_fail && maxLane(simd::abs(dy), 3) <= m_fail;
    }

    int m_width, m_height;
    ColourPlanes m_ref, m_test;
    Encoder m_encoder;
    float m_fail;
    std::vector<Sample> m_samples;
};

simd::vfloat4 mapLanes(const simd::vfloat4& v, float (*f)(float)) {
    return simd::vfloat4(f(v[0]), f(v[1]), f(v[2]), v[3]);
}

/// One correction and how well it explains the test.
struct Candidate {
    double base = 1.0;   ///< the share failing without it, on the samples it is judged on
    double share = 1.0;  ///< the share failing with it
    std::size_t baseFailing = 0;
    std::string what;

    bool explains() const {
        return baseFailing >= kMinFailingSamples && share <= kFarBetter * base;
    }
};

/// Whether `a` explains more than `b`: it is a hint and `b` is not, or it leaves the smaller
/// share of what it was judged on.
bool better(const Candidate& a, const Candidate& b) {
    if (a.explains() != b.explains()) return a.explains();
    return a.share * b.base < b.share * a.base;
}

Candidate candidate(const Sampler::Share& base, const Sampler::Share& corrected, std::string what) {
    return {base.value(), corrected.value(), base.failing, std::move(what)};
}

/// The linear bilinear sample of the test at image point (tx, ty) in pixel units (pixel
/// centres at half-integers), clamped to the edge pixels within half a pixel; nullopt beyond.
std::optional<simd::vfloat4> bilinearTest(const Sampler& s, double px, double py) {
    const double tx = px - 0.5, ty = py - 0.5;
    if (tx < -0.5 || ty < -0.5 || tx > s.width() - 0.5 || ty > s.height() - 0.5)
        return std::nullopt;
    const int x0 = int(std::floor(tx)), y0 = int(std::floor(ty));
    const float wx = float(tx - x0), wy = float(ty - y0);
    const auto at = [&s](int x, int y) {
        return s.test(std::clamp(x, 0, s.width() - 1), std::clamp(y, 0, s.height() - 1));
    };
    return (1.0f - wy) * ((1.0f - wx) * at(x0, y0) + wx * at(x0 + 1, y0)) +
           wy * ((1.0f - wx) * at(x0, y0 + 1) + wx * at(x0 + 1, y0 + 1));
}

/// What a scale factor about the centre means for a camera: the vertical fov taken for the
/// horizontal one shows everything `aspect` times larger, the reverse 1/aspect times.
std::string fovWords(double factor, double aspect) {
    if (std::abs(factor / aspect - 1.0) <= kSameRatio)
        return "the vertical field of view used as the horizontal one?";
    if (std::abs(factor * aspect - 1.0) <= kSameRatio)
        return "the horizontal field of view used as the vertical one?";
    return "another field of view?";
}

/// The best scale factor about the image centre: `horizontal` scales x only; judged on the
/// smooth samples only when `smoothOnly`.
Candidate bestScale(const Sampler& s, const Lookup& ref, bool horizontal, bool smoothOnly) {
    const double cx = 0.5 * s.width(), cy = 0.5 * s.height();
    const auto scaled = [&](double factor) -> Lookup {
        return [&s, cx, cy, factor, horizontal](int x, int y) {
            // The test shows the reference's point (x, y) at centre + (p − centre) · factor.
            return bilinearTest(s, cx + (x + 0.5 - cx) * factor,
                                horizontal ? y + 0.5 : cy + (y + 0.5 - cy) * factor);
        };
    };
    const Lookup plain = [&s](int x, int y) { return std::optional(s.test(x, y)); };
    const Sampler::Share base = s.share(ref, plain, smoothOnly);
    // A coarse search over [1/2, 2] in steps of 2^(1/12), then a fine one around the best.
    double best = 1.0;
    Sampler::Share bestShare;
    double bestValue = 2.0;
    for (int k = -12; k <= 12; ++k) {
        if (k == 0) continue;
        const double factor = std::exp2(k / 12.0);
        const Sampler::Share share = s.share(ref, scaled(factor), smoothOnly);
        if (share.value() < bestValue) bestValue = share.value(), bestShare = share, best = factor;
    }
    const double coarse = best;
    for (int k = -12; k <= 12; ++k) {
        const double factor = coarse * std::exp2(k / 144.0);
        if (std::abs(std::log2(factor)) < 1.0 / 144.0) continue;
        const Sampler::Share share = s.share(ref, scaled(factor), smoothOnly);
        if (share.value() < bestValue) bestValue = share.value(), bestShare = share, best = factor;
    }
    const double aspect = double(s.width()) / double(s.height());
    return candidate(
        base, bestShare,
        horizontal
            ? fmt::format("stretched {:.3g}× horizontally about the centre (another "
                          "aspect ratio?)",
                          best)
            : fmt::format("scaled {:.3g}× about the centre ({})", best, fovWords(best, aspect)));
}

/// S(a) / a for the sRGB encoding S: how much brighter a texel of linear value a shows when its
/// sRGB value is taken for a linear one. Decreasing from +inf at 0 to 1 at 1.
double undecodedGain(double a) { return double(linearToSrgb(float(a))) / a; }

/// The texel value a in (0, 1] with undecodedGain(a) = gain, by bisection; nullopt when the
/// gain is below 1 (the texture shows darker, not brighter).
std::optional<double> texelOfGain(double gain) {
    if (gain < 1.0) return std::nullopt;
    double lo = 1e-4, hi = 1.0;
    if (gain >= undecodedGain(lo)) return lo;
    for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (undecodedGain(mid) > gain ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

/// Textures not decoded from sRGB: the test is the reference with each texel a replaced by its
/// sRGB value S(a), lit alike: test = S(a) · L, reference = a · L per channel. From each
/// channel's ratio the texel a and so the lighting L follow; a white or nearly white light lights
/// the channels alike, so the three L must agree (within 25 %, the light's tint and 8-bit
/// quantisation).
bool explainedByUndecodedTexture(const simd::vfloat4& ref, const simd::vfloat4& test) {
    double lo = HUGE_VAL, hi = 0.0;
    int used = 0;
    for (int c = 0; c < 3; ++c) {
        if (ref[c] < kMinRatioSignal) continue;
        const auto a = texelOfGain(double(test[c]) / double(ref[c]));
        if (!a) return false;
        const double light = double(ref[c]) / *a;
        lo = std::min(lo, light), hi = std::max(hi, light);
        ++used;
    }
    return used >= 2 && hi <= 1.25 * lo;
}

/// The shadow hint: failing samples on the reference's shadowed receiver pixels (outside
/// mirrors), every channel darkened alike by one factor f against the reference, while the
/// lit pixels agree. The shadow then darkens by 1 − f · (1 − alpha) instead of alpha. A factor
/// (1 − alpha)^j is blending j more times, the double_blend class, and no set-up hint.
std::optional<Candidate> shadowBlendHint(const Sampler& s, const Image& reference,
                                         std::optional<double> alpha) {
    if (!alpha || !(*alpha > 0.0 && *alpha < 1.0)) return std::nullopt;
    const auto plane = [&](const char* name) -> const float* {
        const auto c = reference.findChannel(name);
        return c ? reference.channel(*c).data() : nullptr;
    };
    const float* shadow = plane(aov::kShadow);
    const float* receiver = plane(aov::kReceiver);
    const float* mirror = plane(aov::kMirror);
    if (!shadow || !receiver || !mirror) return std::nullopt;
    const auto shadowed = [&](int x, int y) {
        const std::size_t i = std::size_t(y) * std::size_t(s.width()) + std::size_t(x);
        return shadow[i] != 0.0f && receiver[i] != 0.0f && mirror[i] == 0.0f;
    };
    // The factor: the median luminance ratio over failing shadowed samples.
    std::vector<double> ratios;
    const int step = std::max(1, int(std::sqrt(double(reference.pixelCount()) / kSamples)));
    for (int y = step / 2; y < s.height(); y += step)
        for (int x = step / 2; x < s.width(); x += step) {
            const simd::vfloat4 r = s.ref(x, y), t = s.test(x, y);
            if (!shadowed(x, y) || !s.fails(r, t) || luminance(r) < kMinRatioSignal) continue;
            ratios.push_back(double(luminance(t)) / double(luminance(r)));
        }
    if (ratios.size() < kMinFailingSamples) return std::nullopt;
    std::nth_element(ratios.begin(), ratios.begin() + std::ptrdiff_t(ratios.size() / 2),
                     ratios.end());
    const double f = ratios[ratios.size() / 2];
    for (int j = 1; j <= 8; ++j)
        if (std::abs(f / std::pow(1.0 - *alpha, j) - 1.0) <= 0.05) return std::nullopt;
    const Lookup ref = [&s](int x, int y) { return std::optional(s.ref(x, y)); };
    const Lookup plain = [&s](int x, int y) { return std::optional(s.test(x, y)); };
    const Explains byFactor = [&](int x, int y) {
        if (!shadowed(x, y)) return false;
        return !s.fails(float(f) * s.ref(x, y), s.test(x, y));
    };
    const double darkens = 1.0 - f * (1.0 - *alpha);
    std::string why = "premultiplied and straight alpha mixed up in the shadow blend?";
    if (std::abs(darkens / (*alpha * *alpha) - 1.0) <= 0.05)
        why = "alpha multiplied in twice: premultiplied alpha blended as straight?";
    else if (std::abs(darkens / std::sqrt(*alpha) - 1.0) <= 0.05)
        why = "alpha multiplied in once too few: straight alpha blended as premultiplied?";
    return candidate(s.share(ref, plain, false), s.share(ref, plain, false, byFactor),
                     fmt::format("with its shadows darkened by {:.3g} instead of the scene's "
                                 "alpha {:.3g} ({})",
                                 darkens, *alpha, why));
}

std::vector<Candidate> hintCandidates(const Image& reference, const Image& test,
                                      const CompareConfig& config,
                                      std::optional<double> shadowAlpha) {
    const Sampler s(reference, test, config);
    const int w = s.width(), h = s.height();
    const Lookup ref = [&](int x, int y) { return std::optional(s.ref(x, y)); };
    const Lookup plain = [&](int x, int y) { return std::optional(s.test(x, y)); };
    const Sampler::Share base = s.share(ref, plain, false);
    if (base.failing == 0) return {};

    std::vector<Candidate> candidates;
    candidates.push_back(candidate(
        base,
        s.share(
            ref, [&](int x, int y) { return std::optional(s.test(x, h - 1 - y)); }, false),
        "flipped vertically (row 0 at the bottom)"));
    candidates.push_back(candidate(
        base,
        s.share(
            ref, [&](int x, int y) { return std::optional(s.test(w - 1 - x, y)); }, false),
        "flipped horizontally (x growing to the left)"));
    const Candidate encoded = candidate(
        base,
        s.share(
            ref, [&](int x, int y) { return std::optional(mapLanes(s.test(x, y), linearToSrgb)); },
            false),
        "with its values encoded to sRGB once more (the sRGB encoding is missing: linear values "
        "were stored as sRGB)");
    const Candidate decoded = candidate(
        base,
        s.share(
            ref, [&](int x, int y) { return std::optional(mapLanes(s.test(x, y), srgbToLinear)); },
            false),
        "with its values decoded from sRGB once more (sRGB encoded twice: sRGB values were "
        "stored as linear)");
    candidates.push_back(encoded);
    candidates.push_back(decoded);
    // Textures not decoded: only when no transfer curve over the whole image explains as much,
    // since a curve applied to everything also brightens the textures.
    // Judged outside the reference's mirrors, where it has them: a mirror pixel mixes the
    // mirror's own surface into the reflection, and a wrong reflection brightens it too.
    const auto mirrorPlane = reference.findChannel(aov::kMirror);
    const float* mirror = mirrorPlane ? reference.channel(*mirrorPlane).data() : nullptr;
    const Explains outsideMirrors = [&](int x, int y) {
        return !mirror || mirror[std::size_t(y) * std::size_t(w) + std::size_t(x)] == 0.0f;
    };
    Candidate texture = candidate(
        s.share(ref, plain, false, {}, outsideMirrors),
        s.share(
            ref, plain, false,
            [&](int x, int y) { return explainedByUndecodedTexture(s.ref(x, y), s.test(x, y)); },
            outsideMirrors),
        "with its textures' texels decoded from sRGB (textures sampled as linear: declare them "
        "sRGB, e.g. GL_SRGB8_ALPHA8 or three.js colorSpace = SRGBColorSpace)");
    if (texture.share < 0.5 * std::min(encoded.share, decoded.share)) candidates.push_back(texture);
    // Half a pixel off: the test matches the reference resampled between neighbouring pixels.
    Candidate half;
    for (const bool smoothOnly : {false, true}) {
        const Sampler::Share judged = s.share(ref, plain, smoothOnly);
        for (int sy = -1; sy <= 1; ++sy)
            for (int sx = -1; sx <= 1; ++sx) {
                if (sx == 0 && sy == 0) continue;
                const Lookup shifted = [&, sx, sy](int x, int y) -> std::optional<simd::vfloat4> {
                    const int x2 = x + sx, y2 = y + sy;
                    if (x2 < 0 || y2 < 0 || x2 >= w || y2 >= h) return std::nullopt;
                    return 0.25f * (s.ref(x, y) + s.ref(x2, y) + s.ref(x, y2) + s.ref(x2, y2));
                };
                const Candidate c = candidate(
                    judged, s.share(shifted, plain, smoothOnly),
                    fmt::format("shifted by half a pixel ({:+g}, {:+g}) (pixel centres at "
                                "integer coordinates?)",
                                0.5 * sx, 0.5 * sy));
                if (better(c, half)) half = c;
            }
    }
    candidates.push_back(half);
    for (const bool horizontal : {false, true}) {
        const Candidate all = bestScale(s, ref, horizontal, false);
        const Candidate smooth = bestScale(s, ref, horizontal, true);
        candidates.push_back(better(smooth, all) ? smooth : all);
    }
    if (auto shadow = shadowBlendHint(s, reference, shadowAlpha)) candidates.push_back(*shadow);

    std::erase_if(candidates, [](const Candidate& c) { return !c.explains(); });
    // The best explanation first: the least share left relative to what it was judged on.
    std::stable_sort(candidates.begin(), candidates.end(), better);
    return candidates;
}

}  // namespace

}  // namespace stencilref::compare::detail

namespace stencilref::compare {

using namespace detail;

std::vector<std::string> findHints(const Image& reference, const Image& test,
                                   const CompareConfig& config) {
    std::optional<double> alpha;
    const auto& m = reference.metadata();
    if (const auto it = m.find(aov::kMetaShadowAlpha); it != m.end()) {
        try {
            alpha = std::stod(it->second);
        } catch (const std::exception&) {
        }
    }
    std::vector<std::string> hints;
    for (const Candidate& c : hintCandidates(reference, test, config, alpha))
        hints.push_back(
            fmt::format("the test matches far better {}: {:.1f} % of sampled pixels "
                        "fail instead of {:.1f} %",
                        c.what, 100.0 * c.share, 100.0 * c.base));
    return hints;
}

bool hintsReadChannel(const std::string& name) {
    return std::any_of(detail::kHintAovs.begin(), detail::kHintAovs.end(),
                       [&](const char* aov) { return name == aov; });
}

}  // namespace stencilref::compare
