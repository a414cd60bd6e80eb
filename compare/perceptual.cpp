// The advisory perceptual metric: Hector Yee's, as OpenImageIO implements it. It is reported,
// never part of the verdict. OpenImageIO wants interleaved pixels, so the colour is copied into
// two RGB buffers first (timed apart in the bench for that reason); the metric runs in the
// OpenImageIO plugin (core/detail/oiio_plugin.h), loaded only when it is asked for.

#include <algorithm>
#include <cmath>
#include <vector>

#include "compare/detail/compare.h"
#include "compare/detail/perceptual.h"
#include "core/detail/oiio_plugin.h"
#include "core/error.h"

namespace stencilref::compare::detail {

namespace {

std::vector<float> interleavedRgb(const Image& image, int threads) {
    std::vector<float> pixels(3 * image.pixelCount());
    const std::size_t width = std::size_t(image.width());
    forEachRow(image.height(), threads, [&](int y) {
        for (std::size_t c = 0; c < 3; ++c) {
            const float* plane = image.channel(c).data();
            for (std::size_t i = std::size_t(y) * width; i < std::size_t(y + 1) * width; ++i)
                pixels[3 * i + c] = plane[i];
        }
    });
    return pixels;
}

/// Sets to 0 in both buffers every pixel with a NaN or Inf in either, and counts them: Yee's
/// metric sees no difference at a NaN (every comparison with it is false), so an all-NaN test
/// would read "0 pixels differ". These pixels are reported as not compared instead.
std::size_t setAsideNonfinite(std::vector<float>& a, std::vector<float>& b) {
    std::size_t count = 0;
    for (std::size_t i = 0; i < a.size(); i += 3) {
        bool finite = true;
        for (std::size_t c = 0; c < 3; ++c)
            finite = finite && std::isfinite(a[i + c]) && std::isfinite(b[i + c]);
        if (finite) continue;
        ++count;
        for (std::size_t c = 0; c < 3; ++c) a[i + c] = b[i + c] = 0.0f;
    }
    return count;
}

}  // namespace

PerceptualResult measurePerceptual(const Image& reference, const Image& test, int threads) {
    const stencilref::detail::OiioPlugin& oiio = stencilref::detail::oiioPlugin();
    std::vector<float> a = interleavedRgb(reference, threads);
    std::vector<float> b = interleavedRgb(test, threads);
    PerceptualResult r;
    r.nonfinitePixels = setAsideNonfinite(a, b);
    const stencilref::detail::YeeResult yee =
        oiio.compareYee(a.data(), b.data(), reference.width(), reference.height(), threads);
    if (yee.failed < 0) throw Error({}, "the perceptual metric failed: " + yee.error);
    r.pixelsFailed = std::size_t(yee.failed);
    r.maxError = yee.maxError;
    r.x = yee.x;
    r.y = yee.y;
    return r;
}

}  // namespace stencilref::compare::detail
