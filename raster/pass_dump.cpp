// The pass dumps of RasterConfig::dumpPassesDir (detail/pass_dump.h).

#include "raster/detail/pass_dump.h"

#include <cstdint>
#include <system_error>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "core/image.h"
#include "raster/detail/row_order.h"
#include "raster/raster.h"

namespace stencilref::raster::detail {

PassDumper::PassDumper(Framebuffer& framebuffer, std::filesystem::path folder)
    : m_framebuffer(framebuffer), m_folder(std::move(folder)) {}

void PassDumper::beginSample(int sample) {
    m_sample = sample;
    m_pass = 0;
}

void PassDumper::endPass(const std::string& name) {
    const int w = m_framebuffer.width(), h = m_framebuffer.height();
    const std::vector<float> colour = m_framebuffer.readColour();
    const std::vector<std::uint8_t> stencil = m_framebuffer.readStencil();
    Image c(w, h), s(w, h);
    forEachPixelFlipped(w, h, [&](int x, int y, std::size_t gl) {
        for (int k = 0; k < 3; ++k) c.at(std::size_t(k), x, y) = colour[gl * 4 + k];
        const std::uint8_t v = stencil[gl];
        s.at(0, x, y) = (v & kStencilAcceptOnceBit) ? 1.0f : 0.0f;
        s.at(1, x, y) =
            float((v & kStencilReceiverMask) >> kStencilReceiverShift) / float(kMaxReceivers);
        s.at(2, x, y) = float(v & kStencilMirrorMask) / float(kMaxMirrors);
    });
    std::error_code ec;
    std::filesystem::create_directories(m_folder, ec);
    const std::string stem = fmt::format("s{}_{:02}_{}", m_sample, m_pass, name);
    writeImage(c, m_folder / (stem + "_colour.png"));
    writeImage(s, m_folder / (stem + "_stencil.png"));
    ++m_pass;
}

}  // namespace stencilref::raster::detail
