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

/// The heat map's colour for t in [0, 1], sRGB: black, red, yellow, white at 0, 1/3, 2/3, 1.
std::array<float, 3> heat(float t) {
    const float v = 3.0f * std::clamp(t, 0.0f, 1.0f);
    return {std::clamp(v, 0.0f, 1.0f), std::clamp(v - 1.0f, 0.0f, 1.0f),
            std::clamp(v - 2.0f, 0.0f, 1.0f)};
}

void setDisplayColour(Image& image, std::size_t i, const std::array<float, 3>& srgb) {
    for (std::size_t c = 0; c < 3; ++c) image.channel(c)[i] = srgbToLinear(srgb[c]);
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
    detail::forEachRow(reference.height(), config.threads, [&](int y) {
        for (std::size_t i = std::size_t(y) * width; i < std::size_t(y + 1) * width; ++i) {
            const detail::simd::vfloat4 r = ref.load(i), t = tst.load(i);
            bool finite = true;
            for (int c = 0; c < ref.count; ++c)
                finite = finite && detail::finiteLanes(r)[c] && detail::finiteLanes(t)[c];
            if (!finite) {
                setDisplayColour(map, i, {1.0f, 0.0f, 1.0f});
                continue;
            }
            const float d = detail::colourDistance(encoder.encode(r), encoder.encode(t), ref.count);
            setDisplayColour(map, i, heat(float(double(d) * scale)));
        }
    });
    return map;
}

Image makeClassMap(const Image& reference, const CompareResult& result) {
    STENCILREF_CHECK_EQ(result.classMap.size(), reference.pixelCount());
    Image map(reference.width(), reference.height());
    const detail::ColourPlanes ref = detail::colourPlanes(reference, false);
    const std::size_t width = std::size_t(reference.width());
    detail::forEachRow(reference.height(), 0, [&](int y) {
        for (std::size_t i = std::size_t(y) * width; i < std::size_t(y + 1) * width; ++i) {
            const ArtifactClass cls = result.classMap[i];
            if (cls == ArtifactClass::None) {
                // Passing pixels: the reference's luminance, dimmed, so the classes stand out.
                const float lum = detail::luminance(ref.load(i));
                const float grey =
                    std::isfinite(lum) ? 0.35f * linearToSrgb(std::clamp(lum, 0.0f, 1.0f)) : 0.0f;
                setDisplayColour(map, i, {grey, grey, grey});
                continue;
            }
            const std::array<std::uint8_t, 3> c = classColour(cls);
            setDisplayColour(map, i, {c[0] / 255.0f, c[1] / 255.0f, c[2] / 255.0f});
        }
    });
    return map;
}

}  // namespace stencilref::compare
