#pragma once
/// The scene model both renderers read, and its JSON loader (format documented in
/// scenes/README.md). Conventions: right-handed world, y up, metres; colours linear RGB;
/// everything here is already in world space, tessellated into triangles once.

#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "core/aov.h"
#include "scenes/limits.h"
#include "scenes/texture.h"

namespace stencilref {
struct JsonExcerpt;  // core/json.h
}  // namespace stencilref

namespace stencilref::scenes {

/// The current (and only) version of the scene format.
inline constexpr int kFormatVersion = 1;

/// A pinhole camera. right = normalize(cross(forward, up)) as in glm::lookAt.
struct Camera {
    glm::vec3 eye{0.0f, 2.5f, -6.0f};
    glm::vec3 target{0.0f, 0.8f, 0.5f};
    glm::vec3 up{0.0f, 1.0f, 0.0f};
    float fovYDeg = 50.0f;    ///< vertical field of view, degrees, in (0, 180)
    float nearClip = 0.05f;   ///< view-space depth of the near clip plane, > 0
    float farClip = 1000.0f;  ///< view-space depth of the far clip plane, > nearClip
    int width = 640;          ///< pixels, 1..16384
    int height = 480;         ///< pixels, 1..16384

    /// Unit view direction.
    glm::vec3 forward() const;
    /// Unit right vector, normalize(cross(forward, up)).
    glm::vec3 right() const;
    /// Unit up vector of the image plane, cross(right, forward).
    glm::vec3 trueUp() const;
    /// glm::lookAt(eye, target, up): world to right-handed view space (camera looks down -z).
    glm::mat4 view() const;
    /// glm::perspective(fovY, width/height, nearClip, farClip), OpenGL clip space.
    glm::mat4 projection() const;
    /// The world-space direction (unit) through image point (px, py) in pixels, (0, 0) the top
    /// left corner of the image, (width, height) the bottom right; pixel centres are at +0.5.
    /// CameraRays(*this).direction(px, py).
    glm::vec3 rayDirection(float px, float py) const;
    /// Positive view-space depth of world point p: dot(p - eye, forward()).
    float viewDepth(const glm::vec3& p) const;
};

/// The one definition of a camera ray: a camera's ray directions with its basis computed once,
/// so that a renderer's inner loop pays no normalisations but the ray's own.
class CameraRays {
public:
    explicit CameraRays(const Camera& camera);

    /// The world-space unit direction through image point (px, py), as Camera::rayDirection.
    glm::vec3 direction(float px, float py) const {
        // The image plane at distance 1: NDC x in [-1, 1] left to right, y in [-1, 1] bottom to
        // top, so image row 0 (py = 0) is NDC y = +1.
        const float ndcX = 2.0f * px / m_width - 1.0f;
        const float ndcY = 1.0f - 2.0f * py / m_height;
        return glm::normalize(m_forward + (ndcX * m_tanHalf * m_aspect) * m_right +
                              (ndcY * m_tanHalf) * m_up);
    }
    /// The camera's unit view direction.
    const glm::vec3& forward() const { return m_forward; }

private:
    glm::vec3 m_forward, m_right, m_up;
    float m_tanHalf, m_aspect, m_width, m_height;
};

/// The sub-pixel offsets in [0, 1)² used by both renderers for `spp` samples per pixel: one
/// sample at the centre (0.5, 0.5) for spp = 1, else the first spp points of the R2
/// low-discrepancy sequence (Roberts 2018) started at the centre. Deterministic.
std::vector<glm::vec2> sampleOffsets(int spp);

enum class LightType { Point, Directional };

/// A light without distance fall-off.
struct Light {
    LightType type = LightType::Point;
    glm::vec3 position{0.0f};                ///< world space; point lights
    glm::vec3 direction{0.0f, -1.0f, 0.0f};  ///< unit, the way light travels; directional lights
    glm::vec3 color{1.0f};                   ///< linear RGB

    /// The homogeneous light vector of D3DXMatrixShadow: (position, 1) for a point light,
    /// (-direction, 0) for a directional one (pointing towards the light).
    glm::vec4 homogeneous() const;
    /// Unit vector from world point p towards the light (scenes::directionToLight, the one
    /// definition, in scenes/shading.h).
    glm::vec3 directionTo(const glm::vec3& p) const;
};

/// The one shadow-casting light and the darkening of shadowed receiver points.
struct ShadowSettings {
    int light = 0;       ///< index into Scene::lights
    float alpha = 0.5f;  ///< a shadowed point shows (1 - alpha) * lit colour; in [0, 1]
};

/// A surface description. Shading: albedo(uv) * (ambient + sum of colour * max(0, n.l)).
struct Material {
    std::string name;
    glm::vec3 albedo{0.8f};  ///< linear RGB; multiplied by the texture when there is one
    std::shared_ptr<const Texture> texture;  ///< null when untextured
    Filter filter = Filter::Bilinear;
    Wrap wrap = Wrap::Repeat;
};

/// A world-space triangle mesh. positions, normals and uvs always have one entry per vertex
/// (normals are unit; meshes without normals get flat face normals when tessellated; uvs are
/// (0, 0) where the source has none). Front faces are counter-clockwise seen from outside.
/// No triangle is degenerate.
struct Mesh {
    std::vector<glm::vec3> positions;
    std::vector<glm::vec3> normals;
    std::vector<glm::vec2> uvs;
    std::vector<glm::uvec3> triangles;

    std::size_t vertexCount() const { return positions.size(); }
    std::size_t triangleCount() const { return triangles.size(); }
};

/// An axis-aligned box; empty when lo > hi.
struct Bounds {
    glm::vec3 lo{std::numeric_limits<float>::infinity()};
    glm::vec3 hi{-std::numeric_limits<float>::infinity()};
    void extend(const glm::vec3& p);
    void extend(const Bounds& b);
    bool empty() const { return lo.x > hi.x; }
    float diagonal() const;
};

/// One scene object: its objectId is its index in Scene::objects + 1.
struct Object {
    std::string name;
    Mesh mesh;
    int material = 0;          ///< index into Scene::materials
    bool mirror = false;       ///< planar one-sided mirror
    float reflectance = 1.0f;  ///< mirrors: weight of the reflected image, in [0, 1]
    bool receiver = false;     ///< planar shadow receiver
    bool castsShadow = true;   ///< default: true unless mirror or receiver
    /// Mirrors and receivers: the world plane (n, d), n·p + d = 0, n unit and pointing out of the
    /// front faces. Zero for other objects.
    glm::vec4 plane{0.0f};
    Bounds bounds;
};

/// The scene file's keys that say what `stencilref validate` expects of the scene (`expect`,
/// `thresholds`, `reference`, `expectations`). The scene format reserves them; their schema is
/// validate's (validate::readExpectations), so the scenes library keeps them unread.
inline constexpr std::array<const char*, 4> kExpectKeys = {"expect", "thresholds", "reference",
                                                           "expectations"};

/// A complete scene, ready to render.
struct Scene {
    std::filesystem::path path;  ///< the scene file (empty for scenes built in code)
    std::string contentHash;     ///< FNV-1a 64 of the scene file's bytes, 16 hex digits
    /// The files the scene was read from: the scene file, then its textures and OBJ meshes
    /// (empty for scenes built in code). Outputs must not overwrite any of them.
    std::vector<std::filesystem::path> files;
    Camera camera;
    glm::vec3 background{0.127438f, 0.300544f, 0.846873f};  ///< CornflowerBlue (100,149,237) linear
    glm::vec3 ambient{0.2f};
    std::vector<Light> lights;
    std::optional<ShadowSettings> shadow;  ///< absent: no shadows at all
    std::vector<Material> materials;       ///< materials[0] is the default material
    std::vector<Object> objects;
    /// The scene file's kExpectKeys as written, for validate::readExpectations; opaque here.
    /// Null for scenes built in code (which expect nothing).
    std::shared_ptr<const JsonExcerpt> expect;

    std::size_t triangleCount() const;
    Bounds bounds() const;
};

/// The default material given to objects without one: grey 0.8, untextured.
Material defaultMaterial();

/// How a scene is read.
struct LoadOptions {
    /// Refuse the scene when its meshes and textures would take more memory than this, before
    /// they are built (see MemoryBudget in scenes/limits.h).
    std::uint64_t memoryLimit = defaultMemoryLimit();
};

/// Reads, parses and validates a scene file. Relative mesh and texture paths are resolved
/// against the file's folder. Throws stencilref::Error naming the file and the JSON pointer.
Scene loadScene(const std::filesystem::path& path, const LoadOptions& options = {});

/// Parses and validates scene JSON text. `path` names the text in errors and is the base of
/// relative paths (its parent folder).
Scene parseScene(std::string_view text, const std::filesystem::path& path,
                 const LoadOptions& options = {});

/// Validates a scene built in code (the checks loadScene makes after parsing). Throws
/// stencilref::Error with `where` as the file name.
void validateScene(const Scene& scene, const std::string& where);

/// Computes bounds and, for mirrors and receivers, the plane of an object whose mesh is final.
/// Throws stencilref::Error (at `pointer` of `file`) for a zero-area or non-planar surface.
void finishObject(Object& object, const std::string& file, const std::string& pointer);

/// FNV-1a 64 of `bytes`, as 16 lower-case hex digits.
std::string hashBytes(std::string_view bytes);

/// What a renderer records of an image of `scene` it made (aov::writeCommonMetadata): the
/// renderer's name, its samples' `offsets`, the mirror levels drawn and whether shadowLayers
/// counts distinct surfaces, with the scene's file, hash and shadow alpha. Both renderers build
/// their provenance here, so that they cannot record a scene differently.
aov::Provenance renderProvenance(const Scene& scene, const char* renderer,
                                 std::span<const glm::vec2> offsets, int maxDepth, bool layers);

}  // namespace stencilref::scenes
