// The one shading formula (scenes/shading.h) gives the same bits on OpenImageIO's vfloat4 lanes
// as on float, and the float instantiation the bits of the formula spelt with glm, on random
// normals, points and lights (textures off: a texture is sampled on the float path alone).

#include <cstdint>
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "raytrace/detail/shade.h"
#include "scenes/scenes.h"
#include "scenes/shading.h"

namespace stencilref::raytrace {
namespace {

using OIIO::simd::vfloat4;
using scenes::Vec3Of;

std::uint32_t bitsOf(float value) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    return bits;
}

/// One shading query: what a ray hit hands the formula.
struct Query {
    glm::vec3 n0, n1, n2;  ///< unit vertex normals
    float u, v;            ///< barycentrics, u + v <= 1
    glm::vec3 org, dir;    ///< the ray
    float t;               ///< the hit distance
    glm::vec3 albedo;
};

struct RandomScene {
    std::mt19937 random{20240611u};

    float uniform(float lo, float hi) {
        return std::uniform_real_distribution<float>(lo, hi)(random);
    }
    glm::vec3 vector(float lo, float hi) {
        return {uniform(lo, hi), uniform(lo, hi), uniform(lo, hi)};
    }
    glm::vec3 unit() {
        for (;;) {
            const glm::vec3 v = vector(-1.0f, 1.0f);
            if (glm::length(v) > 0.1f) return glm::normalize(v);
        }
    }
    std::vector<scenes::Light> lights(int count) {
        std::vector<scenes::Light> result;
        for (int i = 0; i < count; ++i) {
            scenes::Light light;
            light.type = i % 2 ? scenes::LightType::Directional : scenes::LightType::Point;
            light.position = vector(-20.0f, 20.0f);
            light.direction = unit();
            light.color = vector(0.0f, 2.0f);
            result.push_back(light);
        }
        return result;
    }
    Query query() {
        Query q;
        q.n0 = unit();
        // Neighbouring vertex normals are close, as on a smooth mesh; some are far apart.
        q.n1 = uniform(0.0f, 1.0f) < 0.8f ? glm::normalize(q.n0 + 0.3f * unit()) : unit();
        q.n2 = uniform(0.0f, 1.0f) < 0.8f ? glm::normalize(q.n0 + 0.3f * unit()) : unit();
        q.u = uniform(0.0f, 1.0f);
        q.v = uniform(0.0f, 1.0f - q.u);
        q.org = vector(-10.0f, 10.0f);
        q.dir = unit();
        q.t = uniform(0.0f, 30.0f);
        q.albedo = vector(0.0f, 1.0f);
        return q;
    }
};

Vec3Of<float> of(const glm::vec3& v) { return {v.x, v.y, v.z}; }

/// The float path of the renderer: normal, hit point, shade.
Vec3Of<float> shadeFloat(const Query& q, const glm::vec3& ambient,
                         const std::vector<scenes::Light>& lights) {
    const Vec3Of<float> normal = scenes::interpolateNormal(of(q.n0), of(q.n1), of(q.n2), q.u, q.v);
    const Vec3Of<float> p = detail::pointOnRay(of(q.org), of(q.dir), q.t);
    return scenes::shadeSurface(of(q.albedo), normal, p, ambient, lights);
}

/// Four queries on the lanes of vfloat4.
Vec3Of<vfloat4> shadeLanes(const Query (&q)[4], const glm::vec3& ambient,
                           const std::vector<scenes::Light>& lights) {
    const auto lanes = [&](auto member) {
        return Vec3Of<vfloat4>{
            vfloat4((q[0].*member).x, (q[1].*member).x, (q[2].*member).x, (q[3].*member).x),
            vfloat4((q[0].*member).y, (q[1].*member).y, (q[2].*member).y, (q[3].*member).y),
            vfloat4((q[0].*member).z, (q[1].*member).z, (q[2].*member).z, (q[3].*member).z)};
    };
    const auto scalars = [&](float Query::*member) {
        return vfloat4(q[0].*member, q[1].*member, q[2].*member, q[3].*member);
    };
    const Vec3Of<vfloat4> normal =
        scenes::interpolateNormal(lanes(&Query::n0), lanes(&Query::n1), lanes(&Query::n2),
                                  scalars(&Query::u), scalars(&Query::v));
    const Vec3Of<vfloat4> p =
        detail::pointOnRay(lanes(&Query::org), lanes(&Query::dir), scalars(&Query::t));
    return scenes::shadeSurface(lanes(&Query::albedo), normal, p, ambient, lights);
}

TEST(ShadeSurface, VFloat4LanesHaveTheBitsOfFloatOnRandomInputs) {
    RandomScene random;
    int compared = 0;
    for (int round = 0; round < 200; ++round) {
        const std::vector<scenes::Light> lights = random.lights(1 + round % 4);
        const glm::vec3 ambient = random.vector(0.0f, 0.5f);
        for (int group = 0; group < 50; ++group) {
            Query q[4];
            for (Query& query : q) query = random.query();
            const Vec3Of<vfloat4> lanes = shadeLanes(q, ambient, lights);
            for (int k = 0; k < 4; ++k) {
                const Vec3Of<float> expected = shadeFloat(q[k], ambient, lights);
                ASSERT_EQ(bitsOf(lanes.x[k]), bitsOf(expected.x)) << round << "/" << group;
                ASSERT_EQ(bitsOf(lanes.y[k]), bitsOf(expected.y)) << round << "/" << group;
                ASSERT_EQ(bitsOf(lanes.z[k]), bitsOf(expected.z)) << round << "/" << group;
                ++compared;
            }
        }
    }
    EXPECT_EQ(compared, 200 * 50 * 4);
}

TEST(ShadeSurface, FloatHasTheBitsOfTheFormulaSpeltWithGlm) {
    RandomScene random;
    for (int round = 0; round < 2000; ++round) {
        const std::vector<scenes::Light> lights = random.lights(1 + round % 4);
        const glm::vec3 ambient = random.vector(0.0f, 0.5f);
        const Query q = random.query();
        // docs/architecture.md's formula with glm: the renormalised interpolated normal,
        // albedo · (ambient + Σ colour · max(0, n·l)).
        const glm::vec3 n = glm::normalize((1.0f - q.u - q.v) * q.n0 + q.u * q.n1 + q.v * q.n2);
        const glm::vec3 p = q.org + q.t * q.dir;
        glm::vec3 sum = ambient;
        for (const scenes::Light& light : lights) {
            const glm::vec3 l = light.type == scenes::LightType::Point
                                    ? glm::normalize(light.position - p)
                                    : -light.direction;
            sum += light.color * std::max(0.0f, glm::dot(n, l));
        }
        const glm::vec3 expected = q.albedo * sum;
        const Vec3Of<float> got = shadeFloat(q, ambient, lights);
        ASSERT_EQ(bitsOf(got.x), bitsOf(expected.x)) << round;
        ASSERT_EQ(bitsOf(got.y), bitsOf(expected.y)) << round;
        ASSERT_EQ(bitsOf(got.z), bitsOf(expected.z)) << round;
    }
}

TEST(ShadeSurface, VFloat4ClampsLikeStdMaxOnZerosAndNaN) {
    // std::max(0, x) gives +0 for -0 and for NaN; so must maxps(x, 0) on every lane.
    const float nan = std::numeric_limits<float>::quiet_NaN();
    const vfloat4 x(-0.0f, nan, -2.0f, 3.0f);
    const vfloat4 clamped = scenes::FloatOps<vfloat4>::clampToPositive(x);
    for (int k = 0; k < 4; ++k)
        EXPECT_EQ(bitsOf(clamped[k]), bitsOf(scenes::FloatOps<float>::clampToPositive(x[k]))) << k;
}

}  // namespace
}  // namespace stencilref::raytrace
