// The advisory perceptual metric: Hector Yee's, as OpenImageIO implements it. It is reported,
// never part of the verdict. OpenImageIO wants interleaved pixels, so the colour is copied into
// two RGB buffers first (timed apart in the bench for that reason).

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include "compare/detail/pixels.h"
#include "core/error.h"

namespace stencilref::compare::detail {

namespace {

OIIO::ImageBuf interleavedRgb(const Image& image, int threads) {
    OIIO::ImageSpec spec(image.width(), image.height(), 3, OIIO::TypeDesc::FLOAT);
    OIIO::ImageBuf buffer(spec);
    float* pixels = static_cast<float*>(buffer.localpixels());
    STENCILREF_CHECK(pixels != nullptr);
    const std::size_t width = std::size_t(image.width());
    forEachRow(image.height(), threads, [&](int y) {
        for (std::size_t c = 0; c < 3; ++c) {
            const float* plane = image.channel(c).data();
            for (std::size_t i = std::size_t(y) * width; i < std::size_t(y + 1) * width; ++i)
                pixels[3 * i + c] = plane[i];
        }
    });
    return buffer;
}

}  // namespace

PerceptualResult measurePerceptual(const Image& reference, const Image& test, int threads) {
    const OIIO::ImageBuf a = interleavedRgb(reference, threads);
    const OIIO::ImageBuf b = interleavedRgb(test, threads);
    OIIO::ImageBufAlgo::CompareResults yee;
    const int failed =
        OIIO::ImageBufAlgo::compare_Yee(a, b, yee, 100.0f, 45.0f, OIIO::ROI(), threads);
    PerceptualResult r;
    r.pixelsFailed = std::size_t(std::max(0, failed));
    r.maxError = yee.maxerror;
    r.x = yee.maxx;
    r.y = yee.maxy;
    return r;
}

}  // namespace stencilref::compare::detail
