#pragma once
/// The shading formula of the scene model (docs/architecture.md, "Shading"), written once over
/// a float type F so that a renderer's scalar and SIMD paths run the same arithmetic: F is
/// float, or a SIMD type that holds one value per lane and specialises FloatOps (the ray
/// tracer's is OpenImageIO's simd::vfloat4). The rasterizer's GLSL is the formula's one other
/// spelling, cross-checked by the end-to-end tests.
///
/// Every expression keeps glm's order of operations (dot = x·x + y·y + z·z left to right,
/// normalize(v) = v · (1 / sqrt(dot(v, v)))), so F = float gives glm's bits and each SIMD lane
/// gives the float bits, provided nothing contracts a multiply and an add into an FMA.

#include <algorithm>
#include <cmath>
#include <span>

#include <glm/glm.hpp>

#include "scenes/scenes.h"

namespace stencilref::scenes {

/// Three components of F: a point, a direction or a linear RGB colour (one per lane for SIMD).
template <class F>
struct Vec3Of {
    F x, y, z;
};

/// What the formula needs of F beyond + - * / and a conversion from float (which a SIMD type
/// broadcasts to every lane). A SIMD type specialises it with the same rounding per lane.
template <class F>
struct FloatOps;

template <>
struct FloatOps<float> {
    /// The correctly rounded square root.
    static float squareRoot(float x) { return std::sqrt(x); }
    /// std::max(0, x): +0 for a negative, a zero or a NaN x.
    static float clampToPositive(float x) { return std::max(0.0f, x); }
};

/// `v` in every lane.
template <class F>
Vec3Of<F> broadcast(const glm::vec3& v) {
    return {F(v.x), F(v.y), F(v.z)};
}

/// a·b, as glm::dot adds: (x + y) + z.
template <class F>
F dotProduct(const Vec3Of<F>& a, const Vec3Of<F>& b) {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

/// v / |v|, as glm::normalize computes it: v · (1 / sqrt(v·v)).
template <class F>
Vec3Of<F> normalizeVector(const Vec3Of<F>& v) {
    const F inverseLength = F(1.0f) / FloatOps<F>::squareRoot(dotProduct(v, v));
    return {v.x * inverseLength, v.y * inverseLength, v.z * inverseLength};
}

/// The unit normal at barycentrics (u, v) of a triangle with vertex normals n0, n1, n2 (u weighs
/// n1, v weighs n2): normalize((1 − u − v) n0 + u n1 + v n2), the terms added left to right.
template <class F>
Vec3Of<F> interpolateNormal(const Vec3Of<F>& n0, const Vec3Of<F>& n1, const Vec3Of<F>& n2, F u,
                            F v) {
    const F w = F(1.0f) - u - v;
    return normalizeVector(Vec3Of<F>{w * n0.x + u * n1.x + v * n2.x, w * n0.y + u * n1.y + v * n2.y,
                                     w * n0.z + u * n1.z + v * n2.z});
}

/// The one definition of a light's direction: the unit vector from point p towards `light`,
/// normalize(position − p) for a point light, −direction for a directional one.
/// Light::directionTo is this with F = float.
template <class F>
Vec3Of<F> directionToLight(const Light& light, const Vec3Of<F>& p) {
    if (light.type == LightType::Point)
        return normalizeVector(Vec3Of<F>{F(light.position.x) - p.x, F(light.position.y) - p.y,
                                         F(light.position.z) - p.z});
    return broadcast<F>(-light.direction);
}

/// The lit colour of surface point p before any shadow: albedo · (ambient + Σ colour ·
/// max(0, n·l)) over `lights` in order, no distance fall-off. `normal` is unit; `albedo` is
/// already multiplied by the texture where there is one.
template <class F>
Vec3Of<F> shadeSurface(const Vec3Of<F>& albedo, const Vec3Of<F>& normal, const Vec3Of<F>& p,
                       const glm::vec3& ambient, std::span<const Light> lights) {
    Vec3Of<F> sum = broadcast<F>(ambient);
    for (const Light& light : lights) {
        const F cosine =
            FloatOps<F>::clampToPositive(dotProduct(normal, directionToLight(light, p)));
        sum = {sum.x + F(light.color.x) * cosine, sum.y + F(light.color.y) * cosine,
               sum.z + F(light.color.z) * cosine};
    }
    return {albedo.x * sum.x, albedo.y * sum.y, albedo.z * sum.z};
}

}  // namespace stencilref::scenes
