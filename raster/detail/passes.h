#pragma once
/// The passes of the stencil technique for one sample of a frame (raster/passes.cpp), and the
/// hooks that run around each pass, so that dumps and timings stay out of the passes.

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "raster/detail/gl.h"
#include "raster/detail/gpu_scene.h"
#include "raster/raster.h"
#include "scenes/scenes.h"

namespace stencilref::raster::detail {

/// Called around every pass of a frame: the pass dumps and the bench's timings.
class PassHooks {
public:
    virtual ~PassHooks() = default;
    /// Sample `sample` (0, 1, ...) of the frame begins; its passes follow.
    virtual void beginSample(int sample) { (void)sample; }
    /// A pass begins: none of its GL calls is issued yet.
    virtual void beginPass() {}
    /// Pass `name` ("scene", "shadow", "mirror1.mark", ...) has issued its GL calls, and GL
    /// reported no error.
    virtual void endPass(const std::string& name) { (void)name; }
};

/// Each object's ids in the stencil table (raster.h): mirrors 1..kMaxMirrors, receivers
/// 1..kMaxReceivers, 0 for the others.
struct StencilIds {
    std::vector<int> mirror;    ///< per object
    std::vector<int> receiver;  ///< per object
};

/// What one frame's passes are asked to do.
struct FrameSettings {
    Protections protections;            ///< which protections the passes honour
    std::span<PassHooks* const> hooks;  ///< called around every pass, in this order
};

/// The passes of the technique over one scene and framebuffer; the GL context current.
class StencilPasses {
public:
    /// The scene, its GPU resources, the framebuffer and the ids must outlive the passes.
    StencilPasses(const scenes::Scene& scene, const GpuScene& gpu, Framebuffer& framebuffer,
                  const StencilIds& ids);
    ~StencilPasses();
    StencilPasses(const StencilPasses&) = delete;
    StencilPasses& operator=(const StencilPasses&) = delete;

    /// Clears the framebuffer and draws one sample with `projection` (jittered to the sample's
    /// offset) and `view`: the colour in attachment 0, the AOVs in attachments 1..7, the stencil.
    void drawSample(const FrameSettings& frame, const glm::mat4& projection, const glm::mat4& view);
    /// Clears the framebuffer and draws only step 1, the scene as usual: the baseline that the
    /// bench measures the technique's passes against.
    void drawPlainScene(const FrameSettings& frame, const glm::mat4& projection,
                        const glm::mat4& view);

private:
    void startSample(const FrameSettings& frame, const glm::mat4& projection,
                     const glm::mat4& view);
    void clearFramebuffer();
    void drawScene();
    void drawShadows(const glm::mat4& reflect, int mirrorId, const glm::vec4& mirrorPlane,
                     const std::string& name);
    void drawMirror(std::size_t m);
    bool markMirror(std::size_t m, int id, const std::string& name);
    void resetDepthInMirror(std::size_t m, int id, const std::string& name);
    void drawReflection(std::size_t m, int id, const glm::mat4& reflect, const std::string& name);
    void blendMirrorSurface(std::size_t m, int id, const std::string& name);
    void drawCasters(std::size_t receiver, const DrawParams& params);
    void beginPass();
    void endPass(const std::string& name);

    const scenes::Scene& m_scene;
    const GpuScene& m_gpu;
    Framebuffer& m_framebuffer;
    const StencilIds& m_ids;
    unsigned m_query = 0;  ///< the mark pass's occlusion query

    // The sample being drawn.
    const FrameSettings* m_frame = nullptr;
    glm::mat4 m_projection{1.0f};
    glm::mat4 m_view{1.0f};
};

}  // namespace stencilref::raster::detail
