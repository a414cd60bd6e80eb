// The stencil rasterizer's passes (DESIGN.md, "The rasterizer"; shared/seed-notes.md).
//
// Per sample, with the projection jittered to the sample's sub-pixel offset:
//   scene           every object, back faces culled (CCW fronts); each writes its receiver id
//                   (0 for non-receivers) into the stencil's receiver bits.
//   shadow.<r>      for each receiver r lit from its front: the casters flattened with the
//                   undivided shadow(L, orientTowards(plane, L)), clipped at the plane, not
//                   culled, black at alpha, polygon offset; stencil: that receiver's pixels,
//                   accept-once bit still 0 (then inverted to 1). First a draw that only counts
//                   the flattened fragments into `shadowLayers` (additive).
//   mirror<k>.mark  the mirror, depth tested, writes its id (the whole stencil byte = k).
//   mirror<k>.reset the mirror under stencil == k with depth ALWAYS, glDepthRange(1, 1) (far)
//                   and the background colour: glClear would ignore the stencil test.
//   mirror<k>.reflect  every other object with P * V * R, glFrontFace(GL_CW), clip plane at the
//                   mirror, stencil == k; writes reflected receivers' ids.
//   mirror<k>.shadow   the shadows of every receiver again, flattened then reflected, confined
//                   to that receiver's pixels inside mirror k.
//   mirror<k>.term  the mirror's shaded surface blended in with weight (1 - reflectance).
// The eye behind a mirror's plane skips its passes (the mirror is culled, reflects nothing);
// so does a mirror the mark pass found fully hidden (an occlusion query).
//
// Colour attachment 0 is RGBA32F; attachments 1..7 are the R32F AOVs in aov::Aov's order.
// Only attachment 0 is ever blended (and shadowLayers, additively, in its own draws).

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/type_ptr.hpp>

#include "core/aov.h"
#include "core/error.h"
#include "raster/detail/depth_stencil.h"
#include "raster/detail/gl.h"
#include "raster/detail/row_order.h"
#include "raster/detail/shaders.h"
#include "raster/raster.h"
#include "scenes/matrices.h"

namespace stencilref::raster {

namespace {

using detail::checkGlError;

using aov::Aov;

/// The colour attachment that holds AOV `a` (Mirror..Z; 0 is the colour).
constexpr int attachmentOf(Aov a) { return 1 + int(a); }
constexpr unsigned kWriteColour = 1u;
constexpr unsigned aovBit(Aov a) { return 1u << attachmentOf(a); }
constexpr unsigned kWriteAllAovs = ((1u << (aov::kSharedAovCount + 1)) - 1u) & ~kWriteColour;

const float kInfinity = std::numeric_limits<float>::infinity();

enum class Cull { None, BackCcwFront, BackCwFront };
enum class Blend { None, ShadowDarken, AddLayers, MirrorTerm };

/// Everything a draw sets, applied by applyRenderState.
struct RenderState {
    DepthStencilState depthStencil;
    Cull cull = Cull::BackCcwFront;
    Blend blend = Blend::None;
    float reflectance = 1.0f;  ///< MirrorTerm: dst * r + src * (1 - r)
    unsigned writeMask = kWriteColour | kWriteAllAovs;
    bool clipMirror = false;
    bool clipCaster = false;
    bool polygonOffset = false;
    bool farDepth = false;  ///< glDepthRange(1, 1): every fragment at the far plane
};

void applyRenderState(const RenderState& s) {
    detail::applyDepthStencilState(s.depthStencil);
    if (s.cull == Cull::None) {
        glDisable(GL_CULL_FACE);
    } else {
        glEnable(GL_CULL_FACE);
        glCullFace(GL_BACK);
        glFrontFace(s.cull == Cull::BackCwFront ? GL_CW : GL_CCW);
    }
    for (int i = 0; i <= aov::kSharedAovCount; ++i) {
        const GLboolean on = (s.writeMask >> i) & 1u ? GL_TRUE : GL_FALSE;
        // Colour: A stays 1 (never written by a blended draw).
        glColorMaski(GLuint(i), on, on, on, i == 0 && s.blend != Blend::None ? GL_FALSE : on);
        glDisablei(GL_BLEND, GLuint(i));
    }
    switch (s.blend) {
        case Blend::None:
            break;
        case Blend::ShadowDarken:  // black at alpha: dst * (1 - alpha)
            glEnablei(GL_BLEND, 0);
            glBlendEquation(GL_FUNC_ADD);
            glBlendFunc(GL_ZERO, GL_ONE_MINUS_SRC_ALPHA);
            break;
        case Blend::AddLayers:
            glEnablei(GL_BLEND, GLuint(attachmentOf(Aov::ShadowLayers)));
            glBlendEquation(GL_FUNC_ADD);
            glBlendFunc(GL_ONE, GL_ONE);
            break;
        case Blend::MirrorTerm:
            glEnablei(GL_BLEND, 0);
            glBlendEquation(GL_FUNC_ADD);
            glBlendColor(0.0f, 0.0f, 0.0f, 1.0f - s.reflectance);
            glBlendFunc(GL_CONSTANT_ALPHA, GL_ONE_MINUS_CONSTANT_ALPHA);
            break;
    }
    if (s.clipMirror)
        glEnable(GL_CLIP_DISTANCE0);
    else
        glDisable(GL_CLIP_DISTANCE0);
    if (s.clipCaster)
        glEnable(GL_CLIP_DISTANCE1);
    else
        glDisable(GL_CLIP_DISTANCE1);
    if (s.polygonOffset) {
        // Pull the flattened polygons towards the eye: deterministic, in every variant.
        glEnable(GL_POLYGON_OFFSET_FILL);
        glPolygonOffset(-1.0f, -4.0f);
    } else {
        glDisable(GL_POLYGON_OFFSET_FILL);
    }
    glDepthRange(s.farDepth ? 1.0 : 0.0, 1.0);
}

/// The clip plane of a clip distance that is off: dot((0, 0, 0, 1), p) = w > 0 keeps everything
/// GL keeps. Mesa 22.3's llvmpipe clips by every gl_ClipDistance the vertex shader writes, even
/// with GL_CLIP_DISTANCEi disabled, so a disabled distance must also be written positive.
constexpr glm::vec4 kNoClip{0.0f, 0.0f, 0.0f, 1.0f};

/// The per-draw uniforms.
struct DrawParams {
    glm::mat4 flatten{1.0f};
    glm::mat4 clipFromWorld{1.0f};
    glm::mat4 eyeFromWorld{1.0f};
    glm::vec4 mirrorPlane = kNoClip;
    glm::vec4 casterPlane = kNoClip;
    bool constantColour = false;  ///< draw `colour` and Z = `z` instead of the shaded surface
    glm::vec4 colour{0.0f, 0.0f, 0.0f, 1.0f};
    float z = 0.0f;
    std::array<float, detail::kDrawAovCount> aov{};  ///< Mirror..ShadowLayers of aov::Aov
};

struct GpuMesh {
    GLuint vbo = 0;
    GLuint ebo = 0;
    GLsizei indexCount = 0;
};

using Clock = std::chrono::steady_clock;

}  // namespace

struct Rasterizer::Impl {
    const scenes::Scene& scene;
    detail::GlContext context;
    detail::Program program;
    detail::Framebuffer framebuffer;
    std::vector<GpuMesh> meshes;
    std::vector<GLuint> textures;  // per material, 0 when untextured
    std::vector<int> mirrorIds;    // per object: 1..7 or 0
    std::vector<int> receiverIds;  // per object: 1..15 or 0
    std::vector<PassTiming> timings;
    GLuint query = 0;

    // uniform locations
    int uFlatten, uClipFromWorld, uEyeFromWorld, uMirrorPlane, uCasterPlane, uConstantColor, uColor,
        uZ, uAlbedo, uTextured, uTexture, uAmbient, uLightCount, uLightVector, uLightColor, uAov;

    // the frame being drawn
    const RasterConfig* config = nullptr;
    Protections protections;
    glm::mat4 projection{1.0f};
    glm::mat4 view{1.0f};
    int sampleIndex = 0;
    int passIndex = 0;
    Clock::time_point passStart;

    Impl(const scenes::Scene& s, int threads)
        : scene(s),
          context(threads),
          program(detail::surfaceVertexShader().c_str(), detail::surfaceFragmentShader().c_str(),
                  "surface"),
          framebuffer(s.camera.width, s.camera.height, aov::kSharedAovCount) {
        const GLuint p = program.id();
        uFlatten = program.uniform("uFlatten");
        uClipFromWorld = program.uniform("uClipFromWorld");
        uEyeFromWorld = program.uniform("uEyeFromWorld");
        uMirrorPlane = program.uniform("uMirrorPlane");
        uCasterPlane = program.uniform("uCasterPlane");
        uConstantColor = program.uniform("uConstantColor");
        uColor = program.uniform("uColor");
        uZ = program.uniform("uZ");
        uAlbedo = program.uniform("uAlbedo");
        uTextured = program.uniform("uTextured");
        uTexture = program.uniform("uTexture");
        uAmbient = program.uniform("uAmbient");
        uLightCount = program.uniform("uLightCount");
        uLightVector = program.uniform("uLightVector");
        uLightColor = program.uniform("uLightColor");
        uAov = program.uniform("uAov");
        glUseProgram(p);
        glGenQueries(1, &query);
        allocateStencilIds();
        upload();
        setSceneUniforms();
        checkGlError("uploading the scene");
    }

    ~Impl() {
        context.makeCurrent();
        for (GpuMesh& m : meshes) {
            glDeleteBuffers(1, &m.vbo);
            glDeleteBuffers(1, &m.ebo);
        }
        for (GLuint t : textures)
            if (t) glDeleteTextures(1, &t);
        glDeleteQueries(1, &query);
    }

    std::string sceneName() const {
        return scene.path.empty() ? std::string("scene") : scene.path.string();
    }

    void allocateStencilIds() {
        int mirrors = 0, receivers = 0;
        mirrorIds.assign(scene.objects.size(), 0);
        receiverIds.assign(scene.objects.size(), 0);
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
            if (scene.objects[i].mirror) mirrorIds[i] = ++mirrors;
            if (scene.objects[i].receiver) receiverIds[i] = ++receivers;
        }
        if (mirrors > kMaxMirrors)
            throw Error(sceneName(), "/objects",
                        fmt::format("{} mirrors, the rasterizer's stencil holds at most {} "
                                    "(3 bits of mirror ids)",
                                    mirrors, kMaxMirrors));
        if (receivers > kMaxReceivers)
            throw Error(sceneName(), "/objects",
                        fmt::format("{} shadow receivers, the rasterizer's stencil holds at most "
                                    "{} (4 bits of receiver ids)",
                                    receivers, kMaxReceivers));
        if (scene.lights.size() > std::size_t(kMaxLights))
            throw Error(sceneName(), "/lights",
                        fmt::format("{} lights, the rasterizer's shader takes at most {}",
                                    scene.lights.size(), kMaxLights));
    }

    void upload() {
        for (const scenes::Object& object : scene.objects) {
            const scenes::Mesh& mesh = object.mesh;
            std::vector<float> vertices;
            vertices.reserve(mesh.vertexCount() * 8);
            for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
                const glm::vec3 p = mesh.positions[v];
                const glm::vec3 n = v < mesh.normals.size() ? mesh.normals[v] : glm::vec3(0, 1, 0);
                const glm::vec2 t = v < mesh.uvs.size() ? mesh.uvs[v] : glm::vec2(0.0f);
                vertices.insert(vertices.end(), {p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y});
            }
            GpuMesh gpu;
            glGenBuffers(1, &gpu.vbo);
            glGenBuffers(1, &gpu.ebo);
            glBindBuffer(GL_ARRAY_BUFFER, gpu.vbo);
            glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(float)),
                         vertices.data(), GL_STATIC_DRAW);
            glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.ebo);
            glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                         GLsizeiptr(mesh.triangles.size() * sizeof(glm::uvec3)),
                         mesh.triangles.data(), GL_STATIC_DRAW);
            gpu.indexCount = GLsizei(mesh.triangles.size() * 3);
            meshes.push_back(gpu);
        }
        for (const scenes::Material& material : scene.materials) {
            GLuint texture = 0;
            if (material.texture && material.texture->width > 0 && material.texture->height > 0) {
                const scenes::Texture& t = *material.texture;
                glGenTextures(1, &texture);
                glBindTexture(GL_TEXTURE_2D, texture);
                glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
                // Linear float texels, bottom row first: GL's order, uploaded as they are.
                glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, t.width, t.height, 0, GL_RGB, GL_FLOAT,
                             t.texels.data());
                const GLint filter =
                    material.filter == scenes::Filter::Nearest ? GL_NEAREST : GL_LINEAR;
                const GLint wrap =
                    material.wrap == scenes::Wrap::Repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
                glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
            }
            textures.push_back(texture);
        }
        checkGlError("uploading meshes and textures");
    }

    void setSceneUniforms() {
        glUniform1i(uTexture, 0);
        glUniform3fv(uAmbient, 1, glm::value_ptr(scene.ambient));
        std::vector<glm::vec4> vectors;
        std::vector<glm::vec3> colours;
        for (const scenes::Light& light : scene.lights) {
            vectors.push_back(light.homogeneous());
            colours.push_back(light.color);
        }
        glUniform1i(uLightCount, GLint(vectors.size()));
        if (!vectors.empty()) {
            glUniform4fv(uLightVector, GLsizei(vectors.size()), glm::value_ptr(vectors[0]));
            glUniform3fv(uLightColor, GLsizei(colours.size()), glm::value_ptr(colours[0]));
        }
    }

    void draw(std::size_t objectIndex, const DrawParams& d) {
        const scenes::Object& object = scene.objects[objectIndex];
        glUniformMatrix4fv(uFlatten, 1, GL_FALSE, glm::value_ptr(d.flatten));
        glUniformMatrix4fv(uClipFromWorld, 1, GL_FALSE, glm::value_ptr(d.clipFromWorld));
        glUniformMatrix4fv(uEyeFromWorld, 1, GL_FALSE, glm::value_ptr(d.eyeFromWorld));
        glUniform4fv(uMirrorPlane, 1, glm::value_ptr(d.mirrorPlane));
        glUniform4fv(uCasterPlane, 1, glm::value_ptr(d.casterPlane));
        glUniform1i(uConstantColor, d.constantColour ? 1 : 0);
        glUniform4fv(uColor, 1, glm::value_ptr(d.colour));
        glUniform1f(uZ, d.z);
        glUniform1fv(uAov, GLsizei(d.aov.size()), d.aov.data());
        const std::size_t m = std::size_t(object.material) < scene.materials.size()
                                  ? std::size_t(object.material)
                                  : 0;
        const glm::vec3 albedo =
            m < scene.materials.size() ? scene.materials[m].albedo : glm::vec3(0.8f);
        glUniform3fv(uAlbedo, 1, glm::value_ptr(albedo));
        const GLuint texture = m < textures.size() ? textures[m] : 0;
        glUniform1i(uTextured, texture ? 1 : 0);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, texture);

        const GpuMesh& mesh = meshes[objectIndex];
        glBindBuffer(GL_ARRAY_BUFFER, mesh.vbo);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, mesh.ebo);
        constexpr GLsizei stride = 8 * sizeof(float);
        glEnableVertexAttribArray(0);
        glEnableVertexAttribArray(1);
        glEnableVertexAttribArray(2);
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
        glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride,
                              reinterpret_cast<const void*>(3 * sizeof(float)));
        glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, stride,
                              reinterpret_cast<const void*>(6 * sizeof(float)));
        glDrawElements(GL_TRIANGLES, mesh.indexCount, GL_UNSIGNED_INT, nullptr);
    }

    // --- pass bookkeeping ---------------------------------------------------------------------

    void beginPass() { passStart = Clock::now(); }

    void endPass(const std::string& name) {
        if (config->measurePasses) glFinish();
        checkGlError(fmt::format("pass {}", name));
        const double ms =
            std::chrono::duration<double, std::milli>(Clock::now() - passStart).count();
        auto it = std::find_if(timings.begin(), timings.end(),
                               [&](const PassTiming& t) { return t.name == name; });
        if (it == timings.end())
            timings.push_back({name, ms});
        else
            it->ms += ms;
        if (!config->dumpPassesDir.empty()) dumpPass(name);
        ++passIndex;
    }

    void dumpPass(const std::string& name) {
        const int w = framebuffer.width(), h = framebuffer.height();
        const std::vector<float> colour = framebuffer.readColour();
        const std::vector<std::uint8_t> stencil = framebuffer.readStencil();
        Image c(w, h), s(w, h);
        detail::forEachPixelFlipped(w, h, [&](int x, int y, std::size_t gl) {
            for (int k = 0; k < 3; ++k) c.at(std::size_t(k), x, y) = colour[gl * 4 + k];
            // Stencil made visible: R = accept-once bit, G = receiver id / 15, B = mirror id / 7.
            const std::uint8_t v = stencil[gl];
            s.at(0, x, y) = (v & kStencilAcceptOnceBit) ? 1.0f : 0.0f;
            s.at(1, x, y) =
                float((v & kStencilReceiverMask) >> kStencilReceiverShift) / float(kMaxReceivers);
            s.at(2, x, y) = float(v & kStencilMirrorMask) / float(kMaxMirrors);
        });
        std::error_code ec;
        std::filesystem::create_directories(config->dumpPassesDir, ec);
        const std::string stem = fmt::format("s{}_{:02}_{}", sampleIndex, passIndex, name);
        writeImage(c, config->dumpPassesDir / (stem + "_colour.png"));
        writeImage(s, config->dumpPassesDir / (stem + "_stencil.png"));
    }

    // --- the passes ---------------------------------------------------------------------------

    glm::vec3 eye() const { return scene.camera.eye; }

    void passScene() {
        beginPass();
        RenderState state;
        state.depthStencil.DepthBufferFunction = CompareFunction::Less;
        state.depthStencil.StencilEnable = true;
        state.depthStencil.StencilFunction = CompareFunction::Always;
        state.depthStencil.StencilWriteMask = kStencilReceiverMask;
        state.depthStencil.StencilPass = StencilOperation::Replace;
        applyRenderState(state);
        DrawParams d;
        d.clipFromWorld = projection * view;
        d.eyeFromWorld = view;
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
            const scenes::Object& o = scene.objects[i];
            state.depthStencil.ReferenceStencil = receiverIds[i] << kStencilReceiverShift;
            detail::applyDepthStencilState(state.depthStencil);
            d.aov = {o.mirror ? 1.0f : 0.0f,   0.0f, float(i + 1),
                     o.receiver ? 1.0f : 0.0f, 0.0f, 0.0f};
            draw(i, d);
        }
        endPass("scene");
    }

    /// The shadows on every receiver; `reflect` = I and mirrorId = 0 for the direct view, else
    /// the reflection about mirror `mirrorId`'s plane.
    void passShadows(const glm::mat4& reflect, int mirrorId, const glm::vec4& mirrorPlane,
                     const std::string& name) {
        if (!scene.shadow || scene.shadow->light < 0 ||
            std::size_t(scene.shadow->light) >= scene.lights.size())
            return;
        beginPass();
        const glm::vec4 light = scene.lights[std::size_t(scene.shadow->light)].homogeneous();
        const float alpha = scene.shadow->alpha;
        const bool reflected = mirrorId > 0;
        for (std::size_t r = 0; r < scene.objects.size(); ++r) {
            const scenes::Object& receiver = scene.objects[r];
            if (!receiver.receiver) continue;
            if (scenes::lightSide(receiver.plane, light) <= 0.0f) continue;  // light behind
            const glm::vec4 plane = scenes::orientTowards(receiver.plane, light);
            DrawParams d;
            d.flatten = scenes::shadow(light, plane);
            d.clipFromWorld = projection * view * reflect;
            d.eyeFromWorld = view * reflect;
            d.mirrorPlane = reflected && protections.clipPlane ? mirrorPlane : kNoClip;
            d.casterPlane = protections.casterClip ? plane : kNoClip;
            d.constantColour = true;
            const int ref = (receiverIds[r] << kStencilReceiverShift) | mirrorId;

            // 1. Count the flattened fragments on this receiver's pixels (an AOV, not the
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
            d.aov = {0.0f, 0.0f, 0.0f, 0.0f, 0.0f, 1.0f};
            for (std::size_t c = 0; c < scene.objects.size(); ++c)
                if (c != r && scene.objects[c].castsShadow) draw(c, d);

            // 2. Darken: black at alpha, each pixel once, only on this receiver's pixels.
            RenderState dark = layers;
            dark.blend = Blend::ShadowDarken;
            dark.writeMask = kWriteColour | aovBit(Aov::Shadow);
            std::uint8_t mask = 0;
            if (protections.shadowStencil) mask |= kStencilAcceptOnceBit;
            if (protections.receiverStencil) mask |= kStencilReceiverMask;
            if (reflected && protections.mirrorStencil) mask |= kStencilMirrorMask;
            dark.depthStencil.StencilEnable = mask != 0;
            dark.depthStencil.StencilMask = mask;
            dark.depthStencil.StencilWriteMask =
                protections.shadowStencil ? kStencilAcceptOnceBit : 0;
            dark.depthStencil.StencilPass = StencilOperation::Invert;  // accept bit 0 -> 1
            applyRenderState(dark);
            d.colour = {0.0f, 0.0f, 0.0f, alpha};
            d.aov = {0.0f, 0.0f, 0.0f, 0.0f, 1.0f, 0.0f};
            for (std::size_t c = 0; c < scene.objects.size(); ++c)
                if (c != r && scene.objects[c].castsShadow) draw(c, d);
        }
        endPass(name);
    }

    void passMirror(std::size_t m) {
        const scenes::Object& mirror = scene.objects[m];
        const int id = mirrorIds[m];
        const std::string prefix = fmt::format("mirror{}", id);
        const glm::vec4 plane = mirror.plane;
        // Seen from behind, a mirror is culled like any back face and reflects nothing.
        if (glm::dot(plane, glm::vec4(eye(), 1.0f)) <= 0.0f) return;

        DrawParams direct;
        direct.clipFromWorld = projection * view;
        direct.eyeFromWorld = view;

        // Mark: the mirror's visible pixels get its id (the whole byte: receiver and
        // accept-once bits of what was there before are cleared).
        beginPass();
        RenderState mark;
        mark.writeMask = 0;
        mark.depthStencil.DepthBufferWriteEnable = false;
        mark.depthStencil.StencilEnable = true;
        mark.depthStencil.StencilFunction = CompareFunction::Always;
        mark.depthStencil.ReferenceStencil = id;
        mark.depthStencil.StencilPass = StencilOperation::Replace;
        applyRenderState(mark);
        glBeginQuery(GL_ANY_SAMPLES_PASSED, query);
        draw(m, direct);
        glEndQuery(GL_ANY_SAMPLES_PASSED);
        GLuint visible = 0;
        glGetQueryObjectuiv(query, GL_QUERY_RESULT, &visible);
        endPass(prefix + ".mark");
        if (!visible) return;

        RenderState inside;  // under stencil == id
        inside.depthStencil.StencilEnable = true;
        inside.depthStencil.StencilFunction = CompareFunction::Equal;
        inside.depthStencil.ReferenceStencil = id;
        inside.depthStencil.StencilMask = kStencilMirrorMask;
        inside.depthStencil.StencilWriteMask = 0;

        if (protections.depthReset) {
            beginPass();
            RenderState reset = inside;
            reset.depthStencil.DepthBufferFunction = CompareFunction::Always;
            reset.farDepth = true;
            reset.writeMask = kWriteColour | (kWriteAllAovs & ~aovBit(Aov::Mirror));
            applyRenderState(reset);
            DrawParams d = direct;
            d.constantColour = true;
            d.colour = glm::vec4(scene.background, 1.0f);
            d.z = kInfinity;
            d.aov = {1.0f, 1.0f, 0.0f, 0.0f, 0.0f, 0.0f};
            draw(m, d);
            endPass(prefix + ".reset");
        }

        // The reflected scene: P * V * R, fronts clockwise, clipped at the mirror.
        const glm::mat4 reflect = scenes::reflect(plane);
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
        d.clipFromWorld = projection * view * reflect;
        d.eyeFromWorld = view * reflect;
        d.mirrorPlane = protections.clipPlane ? plane : kNoClip;
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
            if (i == m) continue;  // the mirror is excluded from its own reflection
            const scenes::Object& o = scene.objects[i];
            // Replace writes the reference's receiver bits (write mask) and tests its mirror bits.
            mirrored.depthStencil.ReferenceStencil = (receiverIds[i] << kStencilReceiverShift) | id;
            detail::applyDepthStencilState(mirrored.depthStencil);
            d.aov = {0.0f, 1.0f, float(i + 1), o.receiver ? 1.0f : 0.0f, 0.0f, 0.0f};
            draw(i, d);
        }
        endPass(prefix + ".reflect");

        passShadows(reflect, id, plane, prefix + ".shadow");

        // The mirror's own term: dst * reflectance + shaded surface * (1 - reflectance); it also
        // puts the mirror's depth back for the mirrors that follow.
        beginPass();
        RenderState term = inside;
        term.depthStencil.DepthBufferFunction = CompareFunction::Always;
        term.blend = Blend::MirrorTerm;
        term.reflectance = mirror.reflectance;
        term.writeMask = kWriteColour;
        applyRenderState(term);
        direct.aov = {1.0f, 0.0f, float(m + 1), 0.0f, 0.0f, 0.0f};
        draw(m, direct);
        endPass(prefix + ".term");
    }

    void renderSample(glm::vec2 offset) {
        const scenes::Camera& camera = scene.camera;
        // Pixel (x, y), row 0 at the top, samples the image point (x + ox, y + oy): shift the
        // image so that point lands on GL's pixel centre (NDC x grows right, y grows up).
        const float sx = -2.0f * (offset.x - 0.5f) / float(camera.width);
        const float sy = 2.0f * (offset.y - 0.5f) / float(camera.height);
        projection = glm::translate(glm::mat4(1.0f), glm::vec3(sx, sy, 0.0f)) * camera.projection();
        view = camera.view();
        passIndex = 0;

        framebuffer.bind();
        detail::ClearValues clear;
        clear.colour[0] = scene.background.r;
        clear.colour[1] = scene.background.g;
        clear.colour[2] = scene.background.b;
        clear.colour[3] = 1.0f;
        for (int a = 0; a < aov::kSharedAovCount; ++a)
            clear.channels.push_back(aov::fillValue(Aov(a)));
        detail::clearTargets(clear);
        checkGlError("clearing the framebuffer");

        passScene();
        if (config->scenePassOnly) return;
        passShadows(glm::mat4(1.0f), 0, kNoClip, "shadow");
        for (std::size_t i = 0; i < scene.objects.size(); ++i)
            if (scene.objects[i].mirror) passMirror(i);
    }

    Image render(const RasterConfig& c) {
        if (c.spp < 1) throw Error("raster", fmt::format("--spp must be >= 1, got {}", c.spp));
        context.makeCurrent();
        glUseProgram(program.id());
        config = &c;
        protections = c.protections;
        timings.clear();

        const int w = framebuffer.width(), h = framebuffer.height();
        Image image(w, h);
        const std::vector<glm::vec2> offsets = scenes::sampleOffsets(c.spp);
        std::vector<double> sum(std::size_t(w) * h * 3, 0.0);
        for (std::size_t s = 0; s < offsets.size(); ++s) {
            sampleIndex = int(s);
            renderSample(offsets[s]);
            const std::vector<float> colour = framebuffer.readColour();
            for (std::size_t p = 0; p < std::size_t(w) * h; ++p)
                for (int k = 0; k < 3; ++k) sum[p * 3 + k] += colour[p * 4 + k];
            if (s == 0) readAovs(image);
        }
        detail::forEachPixelFlipped(w, h, [&](int x, int y, std::size_t gl) {
            for (int k = 0; k < 3; ++k)
                image.at(std::size_t(k), x, y) = float(sum[gl * 3 + k] / double(offsets.size()));
            image.at(3, x, y) = 1.0f;
        });
        writeMetadata(image, c, offsets);
        config = nullptr;
        return image;
    }

    void readAovs(Image& image) {
        const int w = framebuffer.width(), h = framebuffer.height();
        for (int a = 0; a < aov::kSharedAovCount; ++a) {
            const std::vector<float> data = framebuffer.readChannel(attachmentOf(Aov(a)));
            const std::size_t c = image.addChannel(aov::channelName(Aov(a)));
            detail::forEachPixelFlipped(
                w, h, [&](int x, int y, std::size_t gl) { image.at(c, x, y) = data[gl]; });
        }
        const std::vector<std::uint8_t> stencil = framebuffer.readStencil();
        const std::size_t c = image.addChannel(aov::kStencil);
        detail::forEachPixelFlipped(
            w, h, [&](int x, int y, std::size_t gl) { image.at(c, x, y) = float(stencil[gl]); });
    }

    void writeMetadata(Image& image, const RasterConfig& c, const std::vector<glm::vec2>& offsets) {
        aov::Provenance provenance;
        provenance.renderer = "raster";
        provenance.spp = c.spp;
        provenance.sampleOffsets = offsets;
        provenance.maxDepth = 1;
        provenance.layers = true;
        provenance.sceneFile = scene.path.string();
        provenance.sceneHash = scene.contentHash;
        if (scene.shadow) provenance.shadowAlpha = scene.shadow->alpha;
        auto& m = image.metadata();
        aov::writeCommonMetadata(m, provenance);
        m[aov::kMetaVariant] = variantName(protections);
        std::string toggles;
        for (const std::string& t : protections.disabledNames())
            toggles += (toggles.empty() ? "" : ",") + t;
        m[aov::kMetaToggles] = toggles;
        m[aov::kMetaGlRenderer] = context.info().renderer;
        m[aov::kMetaGlVersion] = context.info().version;
        m[aov::kMetaMesaVersion] = context.info().mesaVersion;
        m[aov::kMetaLlvmVersion] = context.info().llvmVersion;
    }
};

Rasterizer::Rasterizer(const scenes::Scene& scene, int threads)
    : m_impl(std::make_unique<Impl>(scene, threads)) {}

Rasterizer::~Rasterizer() = default;

Image Rasterizer::render(const RasterConfig& config) { return m_impl->render(config); }

const std::vector<PassTiming>& Rasterizer::passTimings() const { return m_impl->timings; }

const GlInfo& Rasterizer::glInfo() const { return m_impl->context.info(); }

Image rasterize(const scenes::Scene& scene, const RasterConfig& config) {
    Rasterizer rasterizer(scene, config.threads);
    return rasterizer.render(config);
}

}  // namespace stencilref::raster
