// The stencil technique, pass by pass, for one sample (docs/technique.md tells the same steps):
//
//   clear            colour to the background, depth to 1, stencil to 0, AOVs to their fills.
//   scene            every object, back faces culled; each writes its receiver id (0 for the
//                    others) into the stencil's receiver bits.
//   shadow           per receiver lit from its front: the casters flattened with the undivided
//                    shadow matrix, clipped at the receiver plane, not culled, polygon offset.
//                    First a count of the flattened fragments into shadowLayers, then black at
//                    alpha where the stencil holds that receiver and no accept-once bit yet.
//   mirror<k>.mark   the mirror, depth tested, Always + Replace: the stencil byte becomes k.
//   mirror<k>.reset  the mirror again where the stencil is k, depth ALWAYS at the far plane,
//                    in the background colour: the depth inside the mirror is reset.
//   mirror<k>.reflect  every other object through R with the cull flipped and a clip plane at
//                    the mirror, where the stencil is k; it writes the receiver ids it draws.
//   mirror<k>.shadow the shadows again, flattened then reflected, on the reflected receivers.
//   mirror<k>.term   the mirror's own shaded surface blended in with weight 1 - reflectance.
// A mirror seen from behind is culled and reflects nothing; so does one the mark pass finds
// hidden (an occlusion query). Each protection the passes honour is one switch of Protections.

#include <limits>
#include <string>

#include <fmt/format.h>

#include "core/aov.h"
#include "core/error.h"
#include "raster/detail/depth_stencil.h"
#include "raster/detail/passes.h"
#include "raster/detail/render_state.h"
#include "scenes/matrices.h"

namespace stencilref::raster::detail {
namespace {

using aov::Aov;

const float kInfinity = std::numeric_limits<float>::infinity();

/// The receiver id of a stencil reference, in its bits.
int receiverBits(int receiverId) { return receiverId << kStencilReceiverShift; }

}  // namespace

StencilPasses::StencilPasses(const scenes::Scene& scene, const GpuScene& gpu,
                             Framebuffer& framebuffer, const StencilIds& ids)
    : m_scene(scene), m_gpu(gpu), m_framebuffer(framebuffer), m_ids(ids) {
    STENCILREF_CHECK_EQ(m_ids.mirror.size(), scene.objects.size());
    STENCILREF_CHECK_EQ(m_ids.receiver.size(), scene.objects.size());
    glGenQueries(1, &m_query);
}

StencilPasses::~StencilPasses() { glDeleteQueries(1, &m_query); }

void StencilPasses::drawSample(const FrameSettings& frame, const glm::mat4& projection,
                               const glm::mat4& view) {
    startSample(frame, projection, view);
    clearFramebuffer();
    drawScene();
    drawShadows(glm::mat4(1.0f), 0, kNoClip, "shadow");
    for (std::size_t i = 0; i < m_scene.objects.size(); ++i)
        if (m_scene.objects[i].mirror) drawMirror(i);
    m_frame = nullptr;
}

void StencilPasses::drawPlainScene(const FrameSettings& frame, const glm::mat4& projection,
                                   const glm::mat4& view) {
    startSample(frame, projection, view);
    clearFramebuffer();
    drawScene();
    m_frame = nullptr;
}

void StencilPasses::startSample(const FrameSettings& frame, const glm::mat4& projection,
                                const glm::mat4& view) {
    m_frame = &frame;
    m_projection = projection;
    m_view = view;
}

// Clear(Target | DepthBuffer | Stencil, background, 1, 0), and each AOV to its fill value.
void StencilPasses::clearFramebuffer() {
    m_framebuffer.bind();
    ClearValues clear;
    clear.colour[0] = m_scene.background.r;
    clear.colour[1] = m_scene.background.g;
    clear.colour[2] = m_scene.background.b;
    clear.colour[3] = 1.0f;
    for (int a = 0; a < aov::kSharedAovCount; ++a) clear.channels.push_back(aov::fillValue(Aov(a)));
    clearTargets(clear);
    checkGlError("clearing the framebuffer");
}

// Step 1: the scene as usual. The stencil learns which receiver each pixel shows.
void StencilPasses::drawScene() {
    beginPass();
    RenderState state;
    state.depthStencil.DepthBufferFunction = CompareFunction::Less;
    state.depthStencil.StencilEnable = true;
    state.depthStencil.StencilFunction = CompareFunction::Always;
    state.depthStencil.StencilWriteMask = kStencilReceiverMask;
    state.depthStencil.StencilPass = StencilOperation::Replace;
    applyRenderState(state);
    DrawParams d;
    d.clipFromWorld = m_projection * m_view;
    d.eyeFromWorld = m_view;
    for (std::size_t i = 0; i < m_scene.objects.size(); ++i) {
        const scenes::Object& o = m_scene.objects[i];
        state.depthStencil.ReferenceStencil = receiverBits(m_ids.receiver[i]);
        applyDepthStencilState(state.depthStencil);
        d.aov = {.mirror = o.mirror ? 1.0f : 0.0f,
                 .objectId = float(i + 1),
                 .receiver = o.receiver ? 1.0f : 0.0f};
        m_gpu.draw(i, d);
    }
    endPass("scene");
}

// Step 2 (and 3d, inside a mirror): the planar shadows on every receiver. `reflect` is I and
// mirrorId 0 for the direct view, else the reflection about mirror `mirrorId`'s plane.
void StencilPasses::drawShadows(const glm::mat4& reflect, int mirrorId,
                                const glm::vec4& mirrorPlane, const std::string& name) {
    if (!m_scene.shadow) return;
    const Protections& protections = m_frame->protections;
    const std::size_t lightIndex = std::size_t(m_scene.shadow->light);
    STENCILREF_CHECK_LT(lightIndex, m_scene.lights.size());  // validateScene's guarantee
    beginPass();
    const glm::vec4 light = m_scene.lights[lightIndex].homogeneous();
    const float alpha = m_scene.shadow->alpha;
    const bool reflected = mirrorId > 0;
    for (std::size_t r = 0; r < m_scene.objects.size(); ++r) {
        const scenes::Object& receiver = m_scene.objects[r];
        if (!receiver.receiver) continue;
        if (scenes::lightSide(receiver.plane, light) <= 0.0f) continue;  // lit from behind
        // Flatten the casters onto the receiver's plane, turned towards the light so that the
        // undivided w is positive where a shadow can fall (GL clips the rest).
        const glm::vec4 plane = scenes::orientTowards(receiver.plane, light);
        DrawParams d;
        d.flatten = scenes::shadow(light, plane);
        d.clipFromWorld = m_projection * m_view * reflect;
        d.eyeFromWorld = m_view * reflect;
        d.mirrorPlane = reflected && protections.clipPlane ? mirrorPlane : kNoClip;
        d.casterPlane = protections.casterClip ? plane : kNoClip;
        d.constantColour = true;
        const int ref = receiverBits(m_ids.receiver[r]) | mirrorId;

        // a. Count the flattened fragments on this receiver's pixels (an AOV, not the
        //    technique: always confined to the receiver, never accept-once).
        RenderState layers;
        layers.cull = Cull::None;
        layers.blend = Blend::AddLayers;
        layers.writeMask = aovBit(Aov::ShadowLayers);
        layers.clipMirror = reflected && protections.clipPlane;
        layers.clipCaster = protections.casterClip;
        layers.polygonOffset = true;
        layers.depthStencil.DepthBufferWriteEnable = false;
        layers.depthStencil.StencilEnable = true;
        layers.depthStencil.StencilFunction = CompareFunction::Equal;
        layers.depthStencil.ReferenceStencil = ref;
        layers.depthStencil.StencilMask = kStencilReceiverMask | kStencilMirrorMask;
        layers.depthStencil.StencilWriteMask = 0;
        applyRenderState(layers);
        d.aov = {.shadowLayers = 1.0f};
        drawCasters(r, d);

        // b. Darken: black at alpha, each pixel once (the accept-once bit), only on this
        //    receiver's pixels (receiver confinement), inside the mirror when reflected.
        RenderState dark = layers;
        dark.blend = Blend::ShadowDarken;
        dark.writeMask = kWriteColour | aovBit(Aov::Shadow);
        std::uint8_t mask = 0;
        if (protections.shadowStencil) mask |= kStencilAcceptOnceBit;
        if (protections.receiverStencil) mask |= kStencilReceiverMask;
        if (reflected && protections.mirrorStencil) mask |= kStencilMirrorMask;
        dark.depthStencil.StencilEnable = mask != 0;
        dark.depthStencil.StencilMask = mask;
        dark.depthStencil.StencilWriteMask = protections.shadowStencil ? kStencilAcceptOnceBit : 0;
        dark.depthStencil.StencilPass = StencilOperation::Invert;  // accept bit 0 -> 1
        applyRenderState(dark);
        d.colour = {0.0f, 0.0f, 0.0f, alpha};
        d.aov = {.shadow = 1.0f};
        drawCasters(r, d);
    }
    endPass(name);
}

// Step 3: one mirror. Mark its pixels, reset the depth there, draw the reflected scene and its
// shadows inside it, blend its own surface in.
void StencilPasses::drawMirror(std::size_t m) {
    const scenes::Object& mirror = m_scene.objects[m];
    const int id = m_ids.mirror[m];
    const std::string prefix = fmt::format("mirror{}", id);
    // Seen from behind, a mirror is culled like any back face and reflects nothing.
    if (glm::dot(mirror.plane, glm::vec4(m_scene.camera.eye, 1.0f)) <= 0.0f) return;

    if (!markMirror(m, id, prefix + ".mark")) return;
    if (m_frame->protections.depthReset) resetDepthInMirror(m, id, prefix + ".reset");
    const glm::mat4 reflect = scenes::reflect(mirror.plane);
    drawReflection(m, id, reflect, prefix + ".reflect");
    drawShadows(reflect, id, mirror.plane, prefix + ".shadow");
    blendMirrorSurface(m, id, prefix + ".term");
}

// 3a. Mark: Always + Replace, so the mirror's visible pixels hold its id (the whole byte: the
// receiver and accept-once bits of what was there are cleared). False when none is visible.
bool StencilPasses::markMirror(std::size_t m, int id, const std::string& name) {
    beginPass();
    RenderState mark;
    mark.writeMask = 0;
    mark.depthStencil.DepthBufferWriteEnable = false;
    mark.depthStencil.StencilEnable = true;
    mark.depthStencil.StencilFunction = CompareFunction::Always;
    mark.depthStencil.ReferenceStencil = id;
    mark.depthStencil.StencilPass = StencilOperation::Replace;
    applyRenderState(mark);
    DrawParams direct;
    direct.clipFromWorld = m_projection * m_view;
    direct.eyeFromWorld = m_view;
    glBeginQuery(GL_ANY_SAMPLES_PASSED, m_query);
    m_gpu.draw(m, direct);
    glEndQuery(GL_ANY_SAMPLES_PASSED);
    GLuint visible = 0;
    glGetQueryObjectuiv(m_query, GL_QUERY_RESULT, &visible);
    endPass(name);
    return visible != 0;
}

namespace {

/// The stencil test of the passes drawn on the mirror's own pixels: stencil == id, no writes.
RenderState insideMirror(int id) {
    RenderState inside;
    inside.depthStencil.StencilEnable = true;
    inside.depthStencil.StencilFunction = CompareFunction::Equal;
    inside.depthStencil.ReferenceStencil = id;
    inside.depthStencil.StencilMask = kStencilMirrorMask;
    inside.depthStencil.StencilWriteMask = 0;
    return inside;
}

}  // namespace

// 3b. Reset the depth inside the mirror: glClear would ignore the stencil test, so the mirror is
// drawn again where the stencil holds its id, depth ALWAYS at the far plane, in the background
// colour (what a reflection that meets nothing shows).
void StencilPasses::resetDepthInMirror(std::size_t m, int id, const std::string& name) {
    beginPass();
    RenderState reset = insideMirror(id);
    reset.depthStencil.DepthBufferFunction = CompareFunction::Always;
    reset.farDepth = true;
    reset.writeMask = kWriteColour | (kWriteAllAovs & ~aovBit(Aov::Mirror));
    applyRenderState(reset);
    DrawParams d;
    d.clipFromWorld = m_projection * m_view;
    d.eyeFromWorld = m_view;
    d.constantColour = true;
    d.colour = glm::vec4(m_scene.background, 1.0f);
    d.z = kInfinity;
    d.aov = {.mirror = 1.0f, .bounces = 1.0f};
    m_gpu.draw(m, d);
    endPass(name);
}

// 3c. The reflected scene: P * V * R, fronts clockwise (R flips the winding: the cull flip),
// clipped at the mirror's plane, only where the stencil holds the mirror's id.
void StencilPasses::drawReflection(std::size_t m, int id, const glm::mat4& reflect,
                                   const std::string& name) {
    const Protections& protections = m_frame->protections;
    beginPass();
    RenderState mirrored;
    mirrored.depthStencil.DepthBufferFunction = CompareFunction::Less;
    mirrored.depthStencil.StencilEnable = true;
    mirrored.depthStencil.StencilFunction =
        protections.mirrorStencil ? CompareFunction::Equal : CompareFunction::Always;
    mirrored.depthStencil.StencilMask = kStencilMirrorMask;
    mirrored.depthStencil.StencilWriteMask = kStencilReceiverMask;
    mirrored.depthStencil.StencilPass = StencilOperation::Replace;
    mirrored.cull = protections.cullFlip ? Cull::BackCwFront : Cull::BackCcwFront;
    mirrored.clipMirror = protections.clipPlane;
    mirrored.writeMask = kWriteColour | (kWriteAllAovs & ~aovBit(Aov::Mirror));
    applyRenderState(mirrored);
    DrawParams d;
    d.clipFromWorld = m_projection * m_view * reflect;
    d.eyeFromWorld = m_view * reflect;
    d.mirrorPlane = protections.clipPlane ? m_scene.objects[m].plane : kNoClip;
    for (std::size_t i = 0; i < m_scene.objects.size(); ++i) {
        if (i == m) continue;  // the mirror is excluded from its own reflection
        const scenes::Object& o = m_scene.objects[i];
        // Replace writes the reference's receiver bits (write mask) and tests its mirror bits.
        mirrored.depthStencil.ReferenceStencil = receiverBits(m_ids.receiver[i]) | id;
        applyDepthStencilState(mirrored.depthStencil);
        d.aov = {.bounces = 1.0f, .objectId = float(i + 1), .receiver = o.receiver ? 1.0f : 0.0f};
        m_gpu.draw(i, d);
    }
    endPass(name);
}

// 3e. The mirror's own term: dst * reflectance + shaded surface * (1 - reflectance). It also
// puts the mirror's depth back for the mirrors that follow.
void StencilPasses::blendMirrorSurface(std::size_t m, int id, const std::string& name) {
    beginPass();
    RenderState term = insideMirror(id);
    term.depthStencil.DepthBufferFunction = CompareFunction::Always;
    term.blend = Blend::MirrorTerm;
    term.reflectance = m_scene.objects[m].reflectance;
    term.writeMask = kWriteColour;
    applyRenderState(term);
    DrawParams direct;
    direct.clipFromWorld = m_projection * m_view;
    direct.eyeFromWorld = m_view;
    direct.aov = {.mirror = 1.0f, .objectId = float(m + 1)};
    m_gpu.draw(m, direct);
    endPass(name);
}

// Every caster but the receiver itself.
void StencilPasses::drawCasters(std::size_t receiver, const DrawParams& params) {
    for (std::size_t c = 0; c < m_scene.objects.size(); ++c)
        if (c != receiver && m_scene.objects[c].castsShadow) m_gpu.draw(c, params);
}

void StencilPasses::beginPass() {
    for (PassHooks* hooks : m_frame->hooks) hooks->beginPass();
}

void StencilPasses::endPass(const std::string& name) {
    checkGlError(fmt::format("pass {}", name));
    for (PassHooks* hooks : m_frame->hooks) hooks->endPass(name);
}

}  // namespace stencilref::raster::detail
