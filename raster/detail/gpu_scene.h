#pragma once
/// The scene on the GPU: the surface program and its uniforms, one vertex and one index buffer
/// per object, one texture per textured material, and the one draw call every pass uses.

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "raster/detail/gl.h"
#include "raster/detail/shaders.h"
#include "scenes/scenes.h"

namespace stencilref::raster::detail {

/// The plane of a clip distance that is off: dot((0, 0, 0, 1), p) = w > 0 keeps everything GL
/// keeps. Mesa 22.3's llvmpipe clips by every gl_ClipDistance the vertex shader writes, even with
/// GL_CLIP_DISTANCEi disabled, so a disabled distance must also be written positive.
inline constexpr glm::vec4 kNoClip{0.0f, 0.0f, 0.0f, 1.0f};

/// The surface shader's per-draw uniforms (raster/shaders/surface.*.glsl). Matrices are GLM
/// column-vector matrices; planes are (n, d) with n.p + d >= 0 kept.
struct DrawParams {
    glm::mat4 flatten{1.0f};          ///< shadow(L, plane), undivided; I outside the shadows
    glm::mat4 clipFromWorld{1.0f};    ///< P (jittered) * V * R
    glm::mat4 eyeFromWorld{1.0f};     ///< V * R, for the positive view depth Z
    glm::vec4 mirrorPlane = kNoClip;  ///< clip distance 0, of the flattened point
    glm::vec4 casterPlane = kNoClip;  ///< clip distance 1, of the unflattened point
    /// Draw `colour` and Z = `z` instead of the shaded surface and its depth.
    bool constantColour = false;
    glm::vec4 colour{0.0f, 0.0f, 0.0f, 1.0f};
    float z = 0.0f;
    /// The AOVs Mirror..ShadowLayers of aov::Aov, in that order, written by every fragment.
    std::array<float, kDrawAovCount> aov{};
};

/// The message of GL errors `glErrors` (takeGlErrors) while uploading `material`'s texture: the
/// errors, the texture's file (when it has one), the material and the texels' size and memory.
std::string textureUploadMessage(const scenes::Material& material, const std::string& glErrors);
/// The message of GL errors `glErrors` while uploading the vertex and index buffers of `object`:
/// the errors, the object's name, its vertex and triangle counts and the buffers' memory.
std::string meshUploadMessage(const scenes::Object& object, const std::string& glErrors);

/// The surface program and the scene's buffers and textures. Built and used with the OSMesa
/// context current; the scene must outlive it.
class GpuScene {
public:
    /// Compiles the surface program, uploads every object's mesh and every material's texture
    /// and sets the uniforms fixed for the scene (ambient, lights). The scene must be valid
    /// (scenes::validateScene) with at most kMaxLights lights. Throws stencilref::Error when GL
    /// fails, naming the mesh or texture that did not fit.
    explicit GpuScene(const scenes::Scene& scene);
    ~GpuScene();
    GpuScene(const GpuScene&) = delete;
    GpuScene& operator=(const GpuScene&) = delete;

    /// Makes the surface program the current one.
    void useProgram() const;
    /// Snaps every vertex's window position to 1/2^bits pixel from now on (0: no snapping).
    void setSubpixelSnap(int bits) const;
    /// Draws scene object `object` with `params` under the render state already applied.
    void draw(std::size_t object, const DrawParams& params) const;

private:
    struct Mesh {
        unsigned vbo = 0;
        unsigned ebo = 0;
        int indexCount = 0;
    };
    /// The surface program's uniform locations.
    struct Uniforms {
        int flatten, clipFromWorld, eyeFromWorld, mirrorPlane, casterPlane, constantColor, color, z,
            albedo, textured, texture, ambient, lightCount, lightVector, lightColor, aov, snap;
    };

    void uploadMeshes();
    void uploadTextures();
    void setSceneUniforms();

    const scenes::Scene& m_scene;
    Program m_program;
    Uniforms m_uniforms{};
    std::vector<Mesh> m_meshes;        ///< per object
    std::vector<unsigned> m_textures;  ///< per material, 0 when untextured
};

}  // namespace stencilref::raster::detail
