// The scene's buffers, textures and the surface program; the one draw call (detail/gpu_scene.h).

#include "raster/detail/gpu_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include <fmt/format.h>
#include <glm/gtc/type_ptr.hpp>

#include "core/error.h"
#include "raster/raster.h"
#include "scenes/limits.h"
#include "scenes/texture.h"

namespace stencilref::raster::detail {

namespace {

/// The bytes of one vertex (position, normal, uv) and one triangle in the GL buffers.
constexpr std::uint64_t kVertexBytes = 8 * sizeof(float), kTriangleBytes = sizeof(glm::uvec3);
/// The bytes of one RGB32F texel.
constexpr std::uint64_t kTexelBytes = 3 * sizeof(float);

}  // namespace

std::string textureUploadMessage(const scenes::Material& material, const std::string& glErrors) {
    const scenes::Texture& t = *material.texture;
    const std::string file = t.path.empty() ? std::string() : fmt::format(" '{}'", t.path.string());
    const std::uint64_t bytes =
        std::uint64_t(std::max(t.width, 0)) * std::uint64_t(std::max(t.height, 0)) * kTexelBytes;
    return fmt::format("{} uploading the texture{} of material '{}' ({} x {} RGB32F texels, {})",
                       glErrors, file, material.name, t.width, t.height,
                       scenes::formatBytes(bytes));
}

std::string meshUploadMessage(const scenes::Object& object, const std::string& glErrors) {
    const scenes::Mesh& m = object.mesh;
    return fmt::format(
        "{} uploading the mesh of object '{}' ({} vertices, {} triangles, {})", glErrors,
        object.name, m.vertexCount(), m.triangleCount(),
        scenes::formatBytes(m.vertexCount() * kVertexBytes + m.triangleCount() * kTriangleBytes));
}

GpuScene::GpuScene(const scenes::Scene& scene)
    : m_scene(scene),
      m_program(surfaceVertexShader().c_str(), surfaceFragmentShader().c_str(), "surface") {
    m_uniforms.flatten = m_program.uniform("uFlatten");
    m_uniforms.clipFromWorld = m_program.uniform("uClipFromWorld");
    m_uniforms.eyeFromWorld = m_program.uniform("uEyeFromWorld");
    m_uniforms.mirrorPlane = m_program.uniform("uMirrorPlane");
    m_uniforms.casterPlane = m_program.uniform("uCasterPlane");
    m_uniforms.constantColor = m_program.uniform("uConstantColor");
    m_uniforms.color = m_program.uniform("uColor");
    m_uniforms.z = m_program.uniform("uZ");
    m_uniforms.albedo = m_program.uniform("uAlbedo");
    m_uniforms.textured = m_program.uniform("uTextured");
    m_uniforms.texture = m_program.uniform("uTexture");
    m_uniforms.ambient = m_program.uniform("uAmbient");
    m_uniforms.lightCount = m_program.uniform("uLightCount");
    m_uniforms.lightVector = m_program.uniform("uLightVector");
    m_uniforms.lightColor = m_program.uniform("uLightColor");
    m_uniforms.aov = m_program.uniform("uAov");
    m_uniforms.snap = m_program.uniform("uSnap");
    useProgram();
    uploadMeshes();
    uploadTextures();
    setSceneUniforms();
    checkGlError("uploading the scene");
}

GpuScene::~GpuScene() {
    for (Mesh& m : m_meshes) {
        glDeleteBuffers(1, &m.vbo);
        glDeleteBuffers(1, &m.ebo);
    }
    for (GLuint t : m_textures)
        if (t) glDeleteTextures(1, &t);
}

void GpuScene::useProgram() const { glUseProgram(m_program.id()); }

void GpuScene::uploadMeshes() {
    for (const scenes::Object& object : m_scene.objects) {
        const scenes::Mesh& mesh = object.mesh;
        STENCILREF_CHECK_EQ(mesh.normals.size(), mesh.vertexCount());
        STENCILREF_CHECK_EQ(mesh.uvs.size(), mesh.vertexCount());
        // Interleaved position, normal, uv: the attribute layout draw() sets.
        std::vector<float> vertices;
        vertices.reserve(mesh.vertexCount() * 8);
        for (std::size_t v = 0; v < mesh.vertexCount(); ++v) {
            const glm::vec3 p = mesh.positions[v];
            const glm::vec3 n = mesh.normals[v];
            const glm::vec2 t = mesh.uvs[v];
            vertices.insert(vertices.end(), {p.x, p.y, p.z, n.x, n.y, n.z, t.x, t.y});
        }
        Mesh gpu;
        glGenBuffers(1, &gpu.vbo);
        glGenBuffers(1, &gpu.ebo);
        glBindBuffer(GL_ARRAY_BUFFER, gpu.vbo);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(vertices.size() * sizeof(float)), vertices.data(),
                     GL_STATIC_DRAW);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gpu.ebo);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER,
                     GLsizeiptr(mesh.triangles.size() * sizeof(glm::uvec3)), mesh.triangles.data(),
                     GL_STATIC_DRAW);
        gpu.indexCount = GLsizei(mesh.triangles.size() * 3);
        m_meshes.push_back(gpu);
        if (const std::string errors = takeGlErrors(); !errors.empty())
            throw Error("raster", meshUploadMessage(object, errors));
    }
}

void GpuScene::uploadTextures() {
    for (const scenes::Material& material : m_scene.materials) {
        GLuint texture = 0;
        // A texture without texels is drawn as none: GL would sample an incomplete texture.
        if (material.texture && material.texture->width > 0 && material.texture->height > 0) {
            const scenes::Texture& t = *material.texture;
            glGenTextures(1, &texture);
            glBindTexture(GL_TEXTURE_2D, texture);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            // Linear float texels, bottom row first: GL's order, uploaded as they are.
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB32F, t.width, t.height, 0, GL_RGB, GL_FLOAT,
                         t.texels.data());
            if (const std::string errors = takeGlErrors(); !errors.empty()) {
                glDeleteTextures(1, &texture);
                throw Error("raster", textureUploadMessage(material, errors));
            }
            const GLint filter =
                material.filter == scenes::Filter::Nearest ? GL_NEAREST : GL_LINEAR;
            const GLint wrap = material.wrap == scenes::Wrap::Repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE;
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, filter);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, filter);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_BASE_LEVEL, 0);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAX_LEVEL, 0);
        }
        m_textures.push_back(texture);
    }
    checkGlError("setting the textures' parameters");
}

void GpuScene::setSceneUniforms() {
    STENCILREF_CHECK_LE(m_scene.lights.size(), std::size_t(kMaxLights));
    glUniform1i(m_uniforms.texture, 0);
    glUniform3fv(m_uniforms.ambient, 1, glm::value_ptr(m_scene.ambient));
    std::vector<glm::vec4> vectors;
    std::vector<glm::vec3> colours;
    for (const scenes::Light& light : m_scene.lights) {
        vectors.push_back(light.homogeneous());
        colours.push_back(light.color);
    }
    glUniform1i(m_uniforms.lightCount, GLint(vectors.size()));
    if (!vectors.empty()) {
        glUniform4fv(m_uniforms.lightVector, GLsizei(vectors.size()), glm::value_ptr(vectors[0]));
        glUniform3fv(m_uniforms.lightColor, GLsizei(colours.size()), glm::value_ptr(colours[0]));
    }
}

void GpuScene::setSubpixelSnap(int bits) const {
    const float steps = bits > 0 ? std::ldexp(1.0f, bits) : 0.0f;
    glUniform3f(m_uniforms.snap, 0.5f * float(m_scene.camera.width),
                0.5f * float(m_scene.camera.height), steps);
}

void GpuScene::draw(std::size_t object, const DrawParams& d) const {
    glUniformMatrix4fv(m_uniforms.flatten, 1, GL_FALSE, glm::value_ptr(d.flatten));
    glUniformMatrix4fv(m_uniforms.clipFromWorld, 1, GL_FALSE, glm::value_ptr(d.clipFromWorld));
    glUniformMatrix4fv(m_uniforms.eyeFromWorld, 1, GL_FALSE, glm::value_ptr(d.eyeFromWorld));
    glUniform4fv(m_uniforms.mirrorPlane, 1, glm::value_ptr(d.mirrorPlane));
    glUniform4fv(m_uniforms.casterPlane, 1, glm::value_ptr(d.casterPlane));
    glUniform1i(m_uniforms.constantColor, d.constantColour ? 1 : 0);
    glUniform4fv(m_uniforms.color, 1, glm::value_ptr(d.colour));
    glUniform1f(m_uniforms.z, d.z);
    glUniform1fv(m_uniforms.aov, GLsizei(d.aov.size()), d.aov.data());
    // validateScene guarantees the index; the check states it where it is relied on.
    const std::size_t material = std::size_t(m_scene.objects[object].material);
    STENCILREF_CHECK_LT(material, m_scene.materials.size());
    glUniform3fv(m_uniforms.albedo, 1, glm::value_ptr(m_scene.materials[material].albedo));
    const GLuint texture = m_textures[material];
    glUniform1i(m_uniforms.textured, texture ? 1 : 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, texture);

    const Mesh& mesh = m_meshes[object];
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

}  // namespace stencilref::raster::detail
