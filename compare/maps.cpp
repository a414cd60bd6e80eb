// The two maps a user looks at: the difference as a heat map and the class of every pixel.
// Both are images of display colours: the colour planes hold the linear values whose sRGB
// encoding is the intended colour, so that writeImage's PNG shows exactly that colour.

#include <algorithm>
#include <array>
#include <cmath>

#include "compare/detail/pixels.h"
#include "core/error.h"

namespace stencilref::compare {

namespace {

/// The linear value of every 8-bit sRGB level: maps are PNGs, so each colour is chosen as an
/// 8-bit level and stored as the linear value that encodes back to exactly that level.
struct SrgbLevels {
    std::array<float, 256> linear{};
    SrgbLevels() {
        for (int v = 0; v < 256; ++v) linear[std::size_t(v)] = srgbToLinear(float(v) / 255.0f);
    }
    float operator()(float srgb) const {
        return linear[std::size_t(std::lround(std::clamp(srgb, 0.0f, 1.0f) * 255.0f))];
    }
};

/// The heat map's 256 colours (linear), for t = level / 255: black, red, yellow and white at
/// 0, 1/3, 2/3 and 1 in sRGB.
std::array<std::array<float, 3>, 256> heatColours(const SrgbLevels& levels) {
    std::array<std::array<float, 3>, 256> table{};
    for (int k = 0; k < 256; ++k) {
        const float v = 3.0f * float(k) / 255.0f;
        table[std::size_t(k)] = {levels(v), levels(v - 1.0f), levels(v - 2.0f)};
    }
    return table;
}

void setColour(Image& image, std::size_t i, const std::array<float, 3>& linear) {
    for (std::size_t c = 0; c < 3; ++c) image.channel(c)[i] = linear[c];
}

}  // namespace

Image makeDiffMap(const Image& reference, const Image& test, const CompareConfig& config,
                  double scale) {
    STENCILREF_CHECK_EQ(reference.width(), test.width());
    STENCILREF_CHECK_EQ(reference.height(), test.height());
    Image map(reference.width(), reference.height());
    const detail::ColourPlanes ref = detail::colourPlanes(reference, config.compareAlpha);
    const detail::ColourPlanes tst = detail::colourPlanes(test, config.compareAlpha);
    const detail::Encoder encoder(config.space);
    const std::size_t width = std::size_t(reference.width());
    const SrgbLevels levels;
    const auto colours = heatColours(levels);
    const std::array<float, 3> magenta = {1.0f, 0.0f, 1.0f};
    const auto paint = [&](std::size_t i, float difference) {
        const double level = std::clamp(double(difference) * scale, 0.0, 1.0) * 255.0;
        setColour(map, i, colours[std::size_t(std::lround(level))]);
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
                    setColour(map, i + std::size_t(l), magenta);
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
                setColour(map, i, magenta);
        }
    });
    return map;
}

Image makeClassMap(const Image& reference, const CompareResult& result) {
    STENCILREF_CHECK_EQ(result.classMap.size(), reference.pixelCount());
    Image map(reference.width(), reference.height());
    const detail::ColourPlanes ref = detail::colourPlanes(reference, false);
    const std::size_t width = std::size_t(reference.width());
    const SrgbLevels levels;
    std::array<std::array<float, 3>, kClassCount + 1> colours{};
    for (int k = 1; k <= kClassCount; ++k) {
        const std::array<std::uint8_t, 3> c = classColour(ArtifactClass(k));
        for (std::size_t j = 0; j < 3; ++j) colours[std::size_t(k)][j] = levels.linear[c[j]];
    }
    const detail::Encoder srgb(Space::Srgb);
    detail::forEachRow(reference.height(), 0, [&](int y) {
        for (std::size_t i = std::size_t(y) * width; i < std::size_t(y + 1) * width; ++i) {
            const ArtifactClass cls = result.classMap[i];
            if (cls != ArtifactClass::None) {
                setColour(map, i, colours[std::size_t(cls)]);
                continue;
            }
            // Passing pixels: the reference's luminance, dimmed, so the classes stand out.
            const float lum = detail::luminance(ref.load(i));
            const float encoded =
                std::isfinite(lum)
                    ? srgb.encode(detail::simd::vfloat4(std::clamp(lum, 0.0f, 1.0f)))[0]
                    : 0.0f;
            const float grey = levels(0.35f * encoded);
            setColour(map, i, {grey, grey, grey});
        }
    });
    return map;
}

}  // namespace stencilref::compare
