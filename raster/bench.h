#pragma once
/// Benchmark instrumentation of the stencil rasterizer (`stencilref bench raster`), kept apart
/// from raster/raster.h so that a renderer's user sees none of it: frames whose passes are timed
/// one by one, and frames of the plain scene pass alone, the baseline the technique's passes are
/// measured against.

#include <memory>
#include <string>
#include <vector>

#include "core/image.h"
#include "raster/raster.h"
#include "scenes/scenes.h"

namespace stencilref::raster {

/// The time of one pass of a timed frame, in milliseconds, summed over the frame's samples.
struct PassTiming {
    std::string name;  ///< "scene", "shadow", "mirror1.mark", ...
    double ms = 0.0;   ///< wall time, the GPU waited for
};

/// What a timed frame draws besides what its RasterConfig says.
struct BenchOptions {
    /// Only the plain scene pass: no shadows, no mirrors (the bench's baseline).
    bool scenePassOnly = false;
};

/// One timed frame: the image Rasterizer::render would return, and the passes in order.
struct TimedFrame {
    Image image;                     ///< as Rasterizer::render returns it
    std::vector<PassTiming> passes;  ///< in the order they first ran
};

/// A Rasterizer whose frames wait for the GPU after every pass (glFinish), so that each pass's
/// time is its own work. Everything else as Rasterizer (same context, same checks).
class BenchRasterizer {
public:
    /// See Rasterizer::Rasterizer.
    explicit BenchRasterizer(const scenes::Scene& scene, int threads = 0);
    ~BenchRasterizer();
    BenchRasterizer(const BenchRasterizer&) = delete;
    BenchRasterizer& operator=(const BenchRasterizer&) = delete;

    /// Renders one frame as Rasterizer::render does, timing each pass.
    TimedFrame render(const RasterConfig& config, const BenchOptions& options = {});
    /// The context's renderer and version strings.
    const GlInfo& glInfo() const;

private:
    std::unique_ptr<detail::FrameRenderer> m_renderer;
};

}  // namespace stencilref::raster
