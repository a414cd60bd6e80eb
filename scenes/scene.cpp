// Scene-level helpers: bounds, the default material, object planes and whole-scene validation.

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/error.h"
#include "scenes/limits.h"
#include "scenes/matrices.h"
#include "scenes/scenes.h"

namespace stencilref::scenes {

void Bounds::extend(const glm::vec3& p) {
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
}

void Bounds::extend(const Bounds& b) {
    if (b.empty()) return;
    extend(b.lo);
    extend(b.hi);
}

float Bounds::diagonal() const { return empty() ? 0.0f : glm::length(hi - lo); }

std::size_t Scene::triangleCount() const {
    std::size_t n = 0;
    for (const Object& o : objects) n += o.mesh.triangleCount();
    return n;
}

Bounds Scene::bounds() const {
    Bounds b;
    for (const Object& o : objects) b.extend(o.bounds);
    return b;
}

Material defaultMaterial() {
    Material m;
    m.name = "default";
    m.albedo = glm::vec3(0.8f);
    return m;
}

aov::Provenance renderProvenance(const Scene& scene, const char* renderer,
                                 std::span<const glm::vec2> offsets, int maxDepth, bool layers) {
    aov::Provenance provenance;
    provenance.renderer = renderer;
    provenance.spp = int(offsets.size());
    provenance.sampleOffsets = offsets;
    provenance.maxDepth = maxDepth;
    provenance.layers = layers;
    provenance.sceneFile = scene.path.string();
    provenance.sceneHash = scene.contentHash;
    if (scene.shadow) provenance.shadowAlpha = scene.shadow->alpha;
    return provenance;
}

std::string hashBytes(std::string_view bytes) {
    std::uint64_t h = 14695981039346656037ull;  // FNV-1a 64 offset basis
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ull;  // FNV-1a 64 prime
    }
    return fmt::format("{:016x}", h);
}

// Tolerances for "planar", relative to the object's size s (its bounding-box diagonal):
// - zero area: total triangle area below (1e-6 s)²;
// - every vertex within 1e-4 s of the area-weighted mean plane;
// - the triangles face one way: |sum of area vectors| >= 0.999 · sum of their lengths (a folded
//   or two-sided surface fails this even when it is flat).
void finishObject(Object& object, const std::string& file, const std::string& pointer) {
    object.bounds = Bounds{};
    for (const glm::vec3& p : object.mesh.positions) object.bounds.extend(p);
    object.plane = glm::vec4(0.0f);
    if (!object.mirror && !object.receiver) return;

    const char* role = object.mirror ? "mirror" : "receiver";
    const Mesh& mesh = object.mesh;
    const double size = object.bounds.diagonal();
    glm::dvec3 areaVector(0.0);
    glm::dvec3 weightedCentroid(0.0);
    double areaSum = 0.0;
    for (const glm::uvec3& t : mesh.triangles) {
        const glm::dvec3 a(mesh.positions[t.x]), b(mesh.positions[t.y]), c(mesh.positions[t.z]);
        const glm::dvec3 cross = glm::cross(b - a, c - a) * 0.5;
        const double area = glm::length(cross);
        areaVector += cross;
        areaSum += area;
        weightedCentroid += area * (a + b + c) / 3.0;
    }
    if (mesh.triangles.empty() || !(areaSum > 1e-12 * size * size))
        throw Error(file, pointer, fmt::format("a {} must have a non-zero area", role));
    const double facing = glm::length(areaVector);
    if (facing < 0.999 * areaSum)
        throw Error(file, pointer,
                    fmt::format("a {} must be planar and one-sided: its triangles do not all face "
                                "one way (|sum of area vectors| / total area = {:.4g})",
                                role, facing / areaSum));
    const glm::dvec3 n = areaVector / facing;
    const glm::dvec3 centroid = weightedCentroid / areaSum;
    const double d = -glm::dot(n, centroid);
    double worst = 0.0;
    for (const glm::vec3& p : mesh.positions)
        worst = std::max(worst, std::abs(glm::dot(n, glm::dvec3(p)) + d));
    if (worst > 1e-4 * size)
        throw Error(file, pointer,
                    fmt::format("a {} must be planar: a vertex lies {:.4g} from its plane "
                                "(tolerance 1e-4 of its size {:.4g})",
                                role, worst, size));
    object.plane = glm::vec4(glm::vec3(n), float(d));
}

namespace {

std::string lightPointer(int index) { return fmt::format("/lights/{}", index); }

/// The invariants of Mesh that the renderers rely on without checking again.
void validateMesh(const Mesh& mesh, const std::string& where, const std::string& pointer) {
    const std::size_t n = mesh.positions.size();
    if (mesh.normals.size() != n || mesh.uvs.size() != n)
        throw Error(where, pointer,
                    fmt::format("expected one normal and one uv per vertex: {} positions, {} "
                                "normals, {} uvs",
                                n, mesh.normals.size(), mesh.uvs.size()));
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
        const glm::uvec3& tri = mesh.triangles[t];
        if (tri.x >= n || tri.y >= n || tri.z >= n)
            throw Error(where, pointer,
                        fmt::format("triangle {} indexes vertex {}, the mesh has {}", t,
                                    std::max({tri.x, tri.y, tri.z}), n));
    }
}

/// A mirror lying in a receiver's plane, where their bounds overlap, shares its pixels' depth
/// with the receiver: which one the rasterizer shows is decided by depth fighting, which the ray
/// tracer does not do. Refused, naming both objects.
void checkNoMirrorOnAReceiver(const Scene& scene, const std::string& where) {
    const float sceneSize = std::max(scene.bounds().diagonal(), 1e-6f);
    for (std::size_t m = 0; m < scene.objects.size(); ++m) {
        const Object& mirror = scene.objects[m];
        if (!mirror.mirror) continue;
        for (std::size_t r = 0; r < scene.objects.size(); ++r) {
            const Object& receiver = scene.objects[r];
            if (!receiver.receiver) continue;
            const glm::vec4 a = mirror.plane, b = receiver.plane;
            const float side = glm::dot(glm::vec3(a), glm::vec3(b)) < 0.0f ? -1.0f : 1.0f;
            const bool coplanar = glm::length(glm::vec3(a) - side * glm::vec3(b)) <= 1e-5f &&
                                  std::abs(a.w - side * b.w) <= 1e-5f * sceneSize;
            const float slack = 1e-5f * sceneSize;
            const bool overlap =
                glm::all(glm::lessThanEqual(mirror.bounds.lo, receiver.bounds.hi + slack)) &&
                glm::all(glm::lessThanEqual(receiver.bounds.lo, mirror.bounds.hi + slack));
            if (coplanar && overlap)
                throw Error(where, fmt::format("/objects/{}", m),
                            fmt::format("mirror '{}' lies in the plane of receiver '{}' "
                                        "(/objects/{}) where they overlap: the rasterizer would "
                                        "show either by depth fighting",
                                        mirror.name, receiver.name, r));
        }
    }
}

}  // namespace

void validateScene(const Scene& scene, const std::string& where) {
    const Camera& c = scene.camera;
    auto finite3 = [](const glm::vec3& v) {
        return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
    };
    if (!finite3(c.eye) || !finite3(c.target) || !finite3(c.up))
        throw Error(where, "/camera", "eye, target and up must be finite");
    if (c.width < 1 || c.width > kMaxImageSide)
        throw Error(where, "/camera/width",
                    fmt::format("expected an integer in 1..{}, got {}", kMaxImageSide, c.width));
    if (c.height < 1 || c.height > kMaxImageSide)
        throw Error(where, "/camera/height",
                    fmt::format("expected an integer in 1..{}, got {}", kMaxImageSide, c.height));
    if (!(c.fovYDeg > 0.0f && c.fovYDeg < 180.0f))
        throw Error(where, "/camera/fov_y_deg",
                    fmt::format("expected a number of degrees in (0, 180), got {}", c.fovYDeg));
    if (!(c.nearClip > 0.0f) || !std::isfinite(c.nearClip))
        throw Error(where, "/camera/near",
                    fmt::format("expected a positive number, got {}", c.nearClip));
    if (!(c.farClip > c.nearClip) || !std::isfinite(c.farClip))
        throw Error(where, "/camera/far",
                    fmt::format("expected a finite number greater than near ({}), got {}",
                                c.nearClip, c.farClip));
    if (const auto problem = farNearRatioProblem(c.nearClip, c.farClip))
        throw Error(where, "/camera/far", *problem);
    if (const auto problem = pixelAngleProblem(c.fovYDeg, c.height))
        throw Error(where, "/camera/fov_y_deg", *problem);
    const glm::vec3 view = c.target - c.eye;
    const float viewLength = glm::length(view);
    if (!(viewLength > 1e-6f * std::max(1.0f, glm::length(c.eye))))
        throw Error(where, "/camera/target", "the camera's target must differ from its eye");
    if (!(glm::length(c.up) > 0.0f)) throw Error(where, "/camera/up", "expected a non-zero vector");
    const float sine = glm::length(glm::cross(view / viewLength, glm::normalize(c.up)));
    if (!(sine > 1e-4f))
        throw Error(where, "/camera/up",
                    "up must not be parallel to the view direction (target - eye)");

    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
        if (l.type == LightType::Directional && std::abs(glm::length(l.direction) - 1.0f) > 1e-4f)
            throw Error(where, lightPointer(int(i)) + "/direction", "expected a non-zero vector");
    }
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        if (o.mirror && o.receiver)
            throw Error(where, fmt::format("/objects/{}", i),
                        "an object cannot be both a mirror and a receiver");
        if (o.material < 0 || std::size_t(o.material) >= scene.materials.size())
            throw Error(where, fmt::format("/objects/{}/material", i), "undefined material");
        validateMesh(o.mesh, where, fmt::format("/objects/{}/mesh", i));
    }
    checkNoMirrorOnAReceiver(scene, where);
    if (!scene.shadow) return;
    const ShadowSettings& s = *scene.shadow;
    if (s.light < 0 || std::size_t(s.light) >= scene.lights.size())
        throw Error(where, "/shadow/light",
                    scene.lights.empty()
                        ? fmt::format("light {} does not exist: the scene has no lights", s.light)
                        : fmt::format("expected a light index in 0..{}, got {}",
                                      scene.lights.size() - 1, s.light));
    if (!(s.alpha >= 0.0f && s.alpha <= 1.0f))
        throw Error(where, "/shadow/alpha",
                    fmt::format("expected a number in [0, 1], got {}", s.alpha));

    // A light in a receiver's plane makes the shadow matrix singular (P.L = 0). "In the plane"
    // is measured relative to the scene's size (point lights) or as an angle (directional).
    const Light& light = scene.lights[std::size_t(s.light)];
    const glm::vec4 L = light.homogeneous();
    const float sceneSize = std::max(scene.bounds().diagonal(), 1e-6f);
    for (std::size_t i = 0; i < scene.objects.size(); ++i) {
        const Object& o = scene.objects[i];
        if (!o.receiver) continue;
        const float side = lightSide(o.plane, L);
        const bool inPlane = light.type == LightType::Point ? std::abs(side) <= 1e-5f * sceneSize
                                                            : std::abs(side) <= 1e-5f;
        if (inPlane)
            throw Error(
                where, "/shadow/light",
                fmt::format("the shadow light {} {} the plane of receiver '{}' "
                            "(/objects/{}): it can cast no shadow there",
                            s.light, light.type == LightType::Point ? "lies in" : "is parallel to",
                            o.name, i));
    }
}

}  // namespace stencilref::scenes
