// The two maps a user looks at: the difference as a heat map and the class of every pixel.
// Both are pictures: their colours are 8-bit sRGB levels, chosen as such.

#include <algorithm>
#include <array>
#include <cmath>

#include "compare/detail/compare.h"
#include "compare/detail/pixels.h"
#include "core/error.h"

namespace stencilref::compare {

namespace {

using Colour = DisplayImage::Colour;

/// The 8-bit level of an sRGB value in [0, 1] (clamped).
std::uint8_t level(float srgb) {
    return std::uint8_t(std::lround(std::clamp(srgb, 0.0f, 1.0f) * 255.0f));
}

/// The heat map's 256 colours, for t = index / 255: black, red, yellow and white at 0, 1/3, 2/3
/// and 1 in sRGB.
std::array<Colour, 256> heatColours() {
    std::array<Colour, 256> table{};
    for (int k = 0; k < 256; ++k) {
        const float v = 3.0f * float(k) / 255.0f;
        table[std::size_t(k)] = {level(v), level(v - 1.0f), level(v - 2.0f)};
    }
    return table;
}

}  // namespace

DisplayImage makeDiffMap(const Image& reference, const Image& test, const CompareConfig& config,
                         double scale) {
    STENCILREF_CHECK_EQ(reference.width(), test.width());
    STENCILREF_CHECK_EQ(reference.height(), test.height());
    DisplayImage map(reference.width(), reference.height());
    const detail::ColourPlanes ref = detail::colourPlanes(reference, config.compareAlpha);
    const detail::ColourPlanes tst = detail::colourPlanes(test, config.compareAlpha);
    const detail::Encoder encoder(config.space);
    const std::size_t width = std::size_t(reference.width());
    const auto colours = heatColours();
    const Colour magenta = {255, 0, 255};
    const auto paint = [&](std::size_t i, float difference) {
        const double t = std::clamp(double(difference) * scale, 0.0, 1.0) * 255.0;
        map.set(i, colours[std::size_t(std::lround(t))]);
    };
    detail::forEachRow(reference.height(), config.threads, [&](int y) {
        const std::size_t begin = std::size_t(y) * width, end = begin + width;
        std::size_t i = begin;
        // Four pixels at a time, channel by channel, as the metrics pass measures them: the
        // same differences, so the map shows what the figures count.
        for (; i + 4 <= end; i += 4) {
            detail::simd::vfloat4 worst = detail::simd::vfloat4::Zero();
            detail::simd::vbool4 finite(true);
            for (int c = 0; c < ref.count; ++c) {
                detail::simd::vfloat4 r, t;
                r.load(ref.lane[c] + i);
                t.load(tst.lane[c] + i);
                finite = finite & detail::finiteLanes(r) & detail::finiteLanes(t);
                worst = detail::simd::max(worst, detail::simd::abs(encoder.encodePlane(r, c) -
                                                                   encoder.encodePlane(t, c)));
            }
            for (int l = 0; l < 4; ++l) {
                if (finite[l])
                    paint(i + std::size_t(l), worst[l]);
                else
                    map.set(i + std::size_t(l), magenta);
            }
        }
        for (; i < end; ++i) {
            const detail::simd::vfloat4 r = ref.load(i), t = tst.load(i);
            bool finite = true;
            for (int c = 0; c < ref.count; ++c)
                finite = finite && detail::finiteLanes(r)[c] && detail::finiteLanes(t)[c];
            if (finite)
                paint(i, detail::colourDistance(encoder.encode(r), encoder.encode(t), ref.count));
            else
                map.set(i, magenta);
        }
    });
    return map;
}

DisplayImage makeClassMap(const Image& reference, const CompareResult& result) {
    STENCILREF_CHECK_EQ(result.classMap.size(), reference.pixelCount());
    DisplayImage map(reference.width(), reference.height());
    const detail::ColourPlanes ref = detail::colourPlanes(reference, false);
    const std::size_t width = std::size_t(reference.width());
    std::array<Colour, kClassCount + 1> colours{};
    for (int k = 1; k <= kClassCount; ++k) colours[std::size_t(k)] = classColour(ArtifactClass(k));
    // Passing pixels show the reference's luminance, dimmed to 35 % of its sRGB level, so that
    // the classes stand out.
    std::array<std::uint8_t, 256> dimmed{};
    for (int v = 0; v < 256; ++v) dimmed[std::size_t(v)] = std::uint8_t(std::lround(0.35 * v));
    detail::forEachRow(reference.height(), 0, [&](int y) {
        for (std::size_t i = std::size_t(y) * width; i < std::size_t(y + 1) * width; ++i) {
            const ArtifactClass cls = result.classMap[i];
            if (cls != ArtifactClass::None) {
                map.set(i, colours[std::size_t(cls)]);
                continue;
            }
            const float lum = detail::luminance(ref.load(i));
            const std::uint8_t grey = std::isfinite(lum) ? dimmed[linearToSrgb8(lum)] : 0;
            map.set(i, {grey, grey, grey});
        }
    });
    return map;
}

}  // namespace stencilref::compare
