// Hints for engine images: when the test differs nearly everywhere, the cause is usually a
// set-up mistake rather than the technique. Each correction below is tried on a grid of sample
// pixels; one that leaves at most a quarter of the failing samples is reported in one line.

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "compare/detail/pixels.h"

namespace stencilref::compare::detail {

namespace {

/// About this many samples judge each correction.
constexpr double kSamples = 16384.0;
/// A correction is worth a hint when it leaves at most this share of the failing samples.
constexpr double kFarBetter = 0.25;

/// The linear colour a corrected image shows at a sample, or nullopt outside the image.
using Lookup = std::function<std::optional<simd::vfloat4>(int x, int y)>;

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
            for (int x = step / 2; x < m_width; x += step) m_samples.push_back({x, y});
    }

    int width() const { return m_width; }
    int height() const { return m_height; }

    simd::vfloat4 ref(int x, int y) const { return m_ref.load(index(x, y)); }
    simd::vfloat4 test(int x, int y) const { return m_test.load(index(x, y)); }

    /// The share of samples that fail when the reference reads `ref` and the test `test`,
    /// among those both can show (a magnified test lacks the reference's borders); 1 when
    /// fewer than half can.
    double failShare(const Lookup& ref, const Lookup& test) const {
        std::size_t failing = 0, shown = 0;
        for (const auto& [x, y] : m_samples) {
            const auto r = ref(x, y), t = test(x, y);
            if (!r || !t) continue;
            ++shown;
            const float d = colourDistance(m_encoder.encode(*r), m_encoder.encode(*t), 3);
            failing += !(d <= m_fail);
        }
        if (2 * shown < m_samples.size() || shown == 0) return 1.0;
        return double(failing) / double(shown);
    }

private:
    std::size_t index(int x, int y) const { return std::size_t(y) * std::size_t(m_width) + x; }

    int m_width, m_height;
    ColourPlanes m_ref, m_test;
    Encoder m_encoder;
    float m_fail;
    std::vector<std::pair<int, int>> m_samples;
};

simd::vfloat4 mapLanes(const simd::vfloat4& v, float (*f)(float)) {
    return simd::vfloat4(f(v[0]), f(v[1]), f(v[2]), v[3]);
}

struct Candidate {
    double share = 1.0;
    std::string what;
};

/// The best scale factor about the image centre: `horizontal` scales x only.
Candidate bestScale(const Sampler& s, const Lookup& ref, bool horizontal) {
    const double cx = 0.5 * s.width(), cy = 0.5 * s.height();
    const auto scaled = [&](double factor) -> Lookup {
        return [&s, cx, cy, factor, horizontal](int x, int y) -> std::optional<simd::vfloat4> {
            // The test shows the reference's point (x, y) at centre + (p − centre) · factor.
            // Bilinear between pixel centres, clamped to the edge pixels within half a pixel.
            const double tx = cx + (x + 0.5 - cx) * factor - 0.5;
            const double ty = (horizontal ? y + 0.5 : cy + (y + 0.5 - cy) * factor) - 0.5;
            if (tx < -0.5 || ty < -0.5 || tx > s.width() - 0.5 || ty > s.height() - 0.5)
                return std::nullopt;
            const int x0 = int(std::floor(tx)), y0 = int(std::floor(ty));
            const float wx = float(tx - x0), wy = float(ty - y0);
            const auto at = [&s](int px, int py) {
                return s.test(std::clamp(px, 0, s.width() - 1), std::clamp(py, 0, s.height() - 1));
            };
            return (1.0f - wy) * ((1.0f - wx) * at(x0, y0) + wx * at(x0 + 1, y0)) +
                   wy * ((1.0f - wx) * at(x0, y0 + 1) + wx * at(x0 + 1, y0 + 1));
        };
    };
    // A coarse search over [1/2, 2] in steps of 2^(1/12), then a fine one around the best.
    double best = 1.0, bestShare = 2.0;
    for (int k = -12; k <= 12; ++k) {
        if (k == 0) continue;
        const double factor = std::exp2(k / 12.0);
        const double share = s.failShare(ref, scaled(factor));
        if (share < bestShare) bestShare = share, best = factor;
    }
    const double coarse = best;
    for (int k = -12; k <= 12; ++k) {
        const double factor = coarse * std::exp2(k / 144.0);
        if (std::abs(std::log2(factor)) < 1.0 / 144.0) continue;
        const double share = s.failShare(ref, scaled(factor));
        if (share < bestShare) bestShare = share, best = factor;
    }
    Candidate c;
    c.share = bestShare;
    c.what = horizontal
                 ? fmt::format(
                       "stretched {:.3g}× horizontally about the centre (another "
                       "aspect ratio?)",
                       best)
                 : fmt::format("scaled {:.3g}× about the centre (another field of view?)", best);
    return c;
}

}  // namespace

}  // namespace stencilref::compare::detail

namespace stencilref::compare {

using namespace detail;

std::vector<std::string> findHints(const Image& reference, const Image& test,
                                   const CompareConfig& config) {
    const Sampler s(reference, test, config);
    const int w = s.width(), h = s.height();
    const Lookup ref = [&](int x, int y) { return std::optional(s.ref(x, y)); };
    const Lookup plain = [&](int x, int y) { return std::optional(s.test(x, y)); };
    const double base = s.failShare(ref, plain);
    if (base <= 0.0) return {};

    std::vector<Candidate> candidates;
    candidates.push_back(
        {s.failShare(ref, [&](int x, int y) { return std::optional(s.test(x, h - 1 - y)); }),
         "flipped vertically (row 0 at the bottom)"});
    candidates.push_back(
        {s.failShare(
             ref,
             [&](int x, int y) { return std::optional(mapLanes(s.test(x, y), linearToSrgb)); }),
         "with its values encoded to sRGB once more (linear values were stored as sRGB)"});
    candidates.push_back(
        {s.failShare(
             ref,
             [&](int x, int y) { return std::optional(mapLanes(s.test(x, y), srgbToLinear)); }),
         "with its values decoded from sRGB once more (sRGB values were stored as linear)"});
    // Half a pixel off: the test matches the reference resampled between neighbouring pixels.
    Candidate half;
    for (int sy = -1; sy <= 1; ++sy)
        for (int sx = -1; sx <= 1; ++sx) {
            if (sx == 0 && sy == 0) continue;
            const Lookup shifted = [&, sx, sy](int x, int y) -> std::optional<simd::vfloat4> {
                const int x2 = x + sx, y2 = y + sy;
                if (x2 < 0 || y2 < 0 || x2 >= w || y2 >= h) return std::nullopt;
                return 0.25f * (s.ref(x, y) + s.ref(x2, y) + s.ref(x, y2) + s.ref(x2, y2));
            };
            const double share = s.failShare(shifted, plain);
            if (share < half.share)
                half = {share, fmt::format("shifted by half a pixel ({:+g}, {:+g}) (pixel centres "
                                           "at integer coordinates?)",
                                           0.5 * sx, 0.5 * sy)};
        }
    candidates.push_back(half);
    candidates.push_back(bestScale(s, ref, false));
    candidates.push_back(bestScale(s, ref, true));

    std::stable_sort(candidates.begin(), candidates.end(),
                     [](const Candidate& a, const Candidate& b) { return a.share < b.share; });
    std::vector<std::string> hints;
    for (const Candidate& c : candidates)
        if (c.share <= kFarBetter * base)
            hints.push_back(
                fmt::format("the test matches far better {}: {:.1f} % of sampled "
                            "pixels fail instead of {:.1f} %",
                            c.what, 100.0 * c.share, 100.0 * base));
    return hints;
}

}  // namespace stencilref::compare
