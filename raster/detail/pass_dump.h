#pragma once
/// RasterConfig::dumpPassesDir: the colour and the stencil as PNGs after every pass.

#include <filesystem>
#include <string>

#include "raster/detail/gl.h"
#include "raster/detail/passes.h"

namespace stencilref::raster::detail {

/// Writes `s<sample>_<pass index>_<name>_colour.png` and `..._stencil.png` into a folder after
/// each pass. The stencil is made visible: R = accept-once bit, G = receiver id / 15,
/// B = mirror id / 7.
class PassDumper : public PassHooks {
public:
    /// Dumps `framebuffer` into `folder`, created when missing.
    PassDumper(Framebuffer& framebuffer, std::filesystem::path folder);

    void beginSample(int sample) override;
    void endPass(const std::string& name) override;

private:
    Framebuffer& m_framebuffer;
    std::filesystem::path m_folder;
    int m_sample = 0;
    int m_pass = 0;  ///< within the sample
};

}  // namespace stencilref::raster::detail
