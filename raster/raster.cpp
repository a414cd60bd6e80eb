// The Rasterizer: the scene checked and uploaded once, then per frame the samples drawn by the
// passes (raster/passes.cpp), averaged, the AOVs read back from the centre sample, the metadata.

#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/aov.h"
#include "core/error.h"
#include "raster/detail/frame_renderer.h"
#include "raster/detail/pass_dump.h"
#include "raster/detail/render_state.h"
#include "raster/detail/row_order.h"
#include "raster/raster.h"
#include "scenes/limits.h"

namespace stencilref::raster {
namespace detail {
namespace {

/// What a frame takes per pixel: the GL colour target (RGBA32F), the AOV targets (R32F), the
/// depth-stencil buffer, the float accumulation of the samples, and the image read back (R, G,
/// B, A and every AOV) held twice at the end (the image and the file writer's copy).
constexpr std::uint64_t kFrameBytesPerPixel =
    16 + 4 * aov::kSharedAovCount + 4 + 16 + 2 * 4 * (4 + aov::kAovCount);

/// Validates the scene once (everything after trusts it), checks that it fits the stencil
/// table and the shader, and gives each mirror and receiver its stencil id.
StencilIds checkScene(const scenes::Scene& scene, int threads, std::uint64_t memoryLimit) {
    const std::string name = scene.path.empty() ? std::string("scene") : scene.path.string();
    scenes::validateScene(scene, name);
    scenes::checkRenderLimits({.spp = 1, .maxDepth = 1, .threads = threads});
    scenes::checkFrameMemory(scene.camera.width, scene.camera.height, kFrameBytesPerPixel,
                             memoryLimit, "the rasterizer's framebuffers and the image");
    StencilIds ids;
    int mirrors = 0, receivers = 0;
    ids.mirror.assign(scene.objects.size(), 0);
    ids.receiver.assign(scene.objects.size(), 0);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        if (scene.objects[i].mirror) ids.mirror[i] = ++mirrors;
        if (scene.objects[i].receiver) ids.receiver[i] = ++receivers;
    }
    if (mirrors > kMaxMirrors)
        throw Error(name, "/objects",
                    fmt::format("{} mirrors, the rasterizer's stencil holds at most {} "
                                "(3 bits of mirror ids)",
                                mirrors, kMaxMirrors));
    if (receivers > kMaxReceivers)
        throw Error(name, "/objects",
                    fmt::format("{} shadow receivers, the rasterizer's stencil holds at most "
                                "{} (4 bits of receiver ids)",
                                receivers, kMaxReceivers));
    if (scene.lights.size() > std::size_t(kMaxLights))
        throw Error(name, "/lights",
                    fmt::format("{} lights, the rasterizer's shader takes at most {}",
                                scene.lights.size(), kMaxLights));
    return ids;
}

/// The camera's projection shifted so that pixel (x, y), row 0 at the top, samples the image
/// point (x + ox, y + oy): that point lands on GL's pixel centre (NDC x grows right, y up).
glm::mat4 jitteredProjection(const scenes::Camera& camera, glm::vec2 offset) {
    const float sx = -2.0f * (offset.x - 0.5f) / float(camera.width);
    const float sy = 2.0f * (offset.y - 0.5f) / float(camera.height);
    return glm::translate(glm::mat4(1.0f), glm::vec3(sx, sy, 0.0f)) * camera.projection();
}

}  // namespace

FrameRenderer::FrameRenderer(const scenes::Scene& scene, int threads, std::uint64_t memoryLimit)
    : m_scene(scene),
      m_ids(checkScene(scene, threads, memoryLimit)),
      m_context(threads),
      m_gpu(scene),
      m_framebuffer(scene.camera.width, scene.camera.height, aov::kSharedAovCount),
      m_passes(scene, m_gpu, m_framebuffer, m_ids) {}

FrameRenderer::~FrameRenderer() { m_context.makeCurrent(); }

namespace {

/// Checks a deadline around every pass: llvmpipe runs a pass's draws when they are issued or
/// read back, so a pass is the smallest step that the host can stop between.
class DeadlineHook final : public PassHooks {
public:
    DeadlineHook(const Deadline& deadline, std::string file)
        : m_deadline(deadline), m_file(std::move(file)) {}
    void beginPass() override { m_deadline.check(m_file); }
    void endPass(const std::string&) override { m_deadline.check(m_file); }

private:
    const Deadline& m_deadline;
    std::string m_file;
};

}  // namespace

Image FrameRenderer::render(const RasterConfig& config, PassHooks* hooks, bool scenePassOnly) {
    scenes::checkRenderLimits({.spp = config.spp, .maxDepth = 1, .threads = config.threads});
    m_context.makeCurrent();
    if (config.subpixelBits < 0 || config.subpixelBits > kMaxSubpixelBits)
        throw Error({}, fmt::format("sub-pixel bits {} is not in 0..{}", config.subpixelBits,
                                    kMaxSubpixelBits));
    m_gpu.useProgram();
    m_gpu.setSubpixelSnap(config.subpixelBits);
    std::optional<PassDumper> dumper;
    std::vector<PassHooks*> allHooks;
    DeadlineHook deadline(config.deadline, m_scene.path.string());
    if (config.deadline.limited()) allHooks.push_back(&deadline);
    if (hooks) allHooks.push_back(hooks);
    if (!config.dumpPassesDir.empty())
        allHooks.push_back(&dumper.emplace(m_framebuffer, config.dumpPassesDir));
    const FrameSettings frame{config.protections, allHooks};

    const int w = m_framebuffer.width(), h = m_framebuffer.height();
    Image image(w, h);
    const std::vector<glm::vec2> offsets = scenes::sampleOffsets(config.spp);
    std::vector<double> sum(std::size_t(w) * h * 3, 0.0);
    for (std::size_t s = 0; s < offsets.size(); ++s) {
        config.deadline.check(m_scene.path.string());
        for (PassHooks* hook : allHooks) hook->beginSample(int(s));
        const glm::mat4 projection = jitteredProjection(m_scene.camera, offsets[s]);
        if (scenePassOnly)
            m_passes.drawPlainScene(frame, projection, m_scene.camera.view());
        else
            m_passes.drawSample(frame, projection, m_scene.camera.view());
        const std::vector<float> colour = m_framebuffer.readColour();
        for (std::size_t p = 0; p < std::size_t(w) * h; ++p)
            for (int k = 0; k < 3; ++k) sum[p * 3 + k] += colour[p * 4 + k];
        if (s == 0) readAovs(image);
    }
    forEachPixelFlipped(w, h, [&](int x, int y, std::size_t gl) {
        for (int k = 0; k < 3; ++k)
            image.at(std::size_t(k), x, y) = float(sum[gl * 3 + k] / double(offsets.size()));
        image.at(3, x, y) = 1.0f;
    });
    writeMetadata(image, config, offsets);
    return image;
}

// The R32F attachments hold aov::Aov's Mirror..Z; the stencil is the last channel.
void FrameRenderer::readAovs(Image& image) {
    const int w = m_framebuffer.width(), h = m_framebuffer.height();
    for (int a = 0; a < aov::kSharedAovCount; ++a) {
        const std::vector<float> data = m_framebuffer.readChannel(attachmentOf(aov::Aov(a)));
        const std::size_t c = image.addChannel(aov::channelName(aov::Aov(a)));
        forEachPixelFlipped(w, h,
                            [&](int x, int y, std::size_t gl) { image.at(c, x, y) = data[gl]; });
    }
    const std::vector<std::uint8_t> stencil = m_framebuffer.readStencil();
    const std::size_t c = image.addChannel(aov::kStencil);
    forEachPixelFlipped(
        w, h, [&](int x, int y, std::size_t gl) { image.at(c, x, y) = float(stencil[gl]); });
}

void FrameRenderer::writeMetadata(Image& image, const RasterConfig& config,
                                  std::span<const glm::vec2> offsets) const {
    STENCILREF_CHECK_EQ(std::size_t(config.spp), offsets.size());
    // One mirror level; shadowLayers counts the distinct caster surfaces of the additive draws.
    auto& m = image.metadata();
    aov::writeCommonMetadata(m, scenes::renderProvenance(m_scene, "raster", offsets, 1, true));
    m[aov::kMetaVariant] = variantName(config.protections);
    std::string toggles;
    for (const std::string& t : config.protections.disabledNames())
        toggles += (toggles.empty() ? "" : ",") + t;
    m[aov::kMetaToggles] = toggles;
    m[aov::kMetaGlRenderer] = glInfo().renderer;
    m[aov::kMetaGlVersion] = glInfo().version;
    m[aov::kMetaMesaVersion] = glInfo().mesaVersion;
    m[aov::kMetaLlvmVersion] = glInfo().llvmVersion;
    if (config.subpixelBits > 0) m[aov::kMetaSubpixelBits] = std::to_string(config.subpixelBits);
}

}  // namespace detail

Rasterizer::Rasterizer(const scenes::Scene& scene, int threads, std::uint64_t memoryLimit)
    : m_renderer(std::make_unique<detail::FrameRenderer>(scene, threads, memoryLimit)) {}

Rasterizer::~Rasterizer() = default;

Image Rasterizer::render(const RasterConfig& config) { return m_renderer->render(config); }

const GlInfo& Rasterizer::glInfo() const { return m_renderer->glInfo(); }

Image rasterize(const scenes::Scene& scene, const RasterConfig& config) {
    Rasterizer rasterizer(scene, config.threads);
    return rasterizer.render(config);
}

}  // namespace stencilref::raster
