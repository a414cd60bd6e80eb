#pragma once
/// What a Rasterizer is, shared with raster/bench.h's BenchRasterizer: the context, the scene on
/// the GPU, the framebuffer, the passes, and the frame around them (samples, read-back,
/// metadata).

#include <span>

#include <glm/glm.hpp>

#include <cstdint>
#include "core/image.h"
#include "raster/detail/gl.h"
#include "raster/detail/gpu_scene.h"
#include "raster/detail/passes.h"
#include "raster/raster.h"

#include "scenes/scenes.h"

namespace stencilref::raster::detail {

/// Everything Rasterizer promises, plus the bench's hooks.
class FrameRenderer {
public:
    /// See Rasterizer::Rasterizer.
    FrameRenderer(const scenes::Scene& scene, int threads, std::uint64_t memoryLimit);
    ~FrameRenderer();
    FrameRenderer(const FrameRenderer&) = delete;
    FrameRenderer& operator=(const FrameRenderer&) = delete;

    /// Rasterizer::render, with `hooks` (may be null) called around every pass, and only the
    /// plain scene pass when `scenePassOnly`.
    Image render(const RasterConfig& config, PassHooks* hooks = nullptr,
                 bool scenePassOnly = false);
    /// The context's renderer and version strings.
    const GlInfo& glInfo() const { return m_context.info(); }

private:
    void readAovs(Image& image);
    void writeMetadata(Image& image, const RasterConfig& config,
                       std::span<const glm::vec2> offsets) const;

    const scenes::Scene& m_scene;
    StencilIds m_ids;  ///< first: computed while the scene is checked, before any GL call
    GlContext m_context;
    GpuScene m_gpu;
    Framebuffer m_framebuffer;
    StencilPasses m_passes;
};

}  // namespace stencilref::raster::detail
