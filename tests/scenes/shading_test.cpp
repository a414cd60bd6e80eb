// The one light direction and the shading formula, with F = float, against numbers worked out
// here by hand or in double precision.

#include <cmath>

#include <gtest/gtest.h>

#include "scenes/scenes.h"
#include "scenes/shading.h"

namespace stencilref::scenes {
namespace {

Light pointLight(glm::vec3 position, glm::vec3 color = glm::vec3(1.0f)) {
    Light light;
    light.type = LightType::Point;
    light.position = position;
    light.color = color;
    return light;
}

Light directionalLight(glm::vec3 direction, glm::vec3 color = glm::vec3(1.0f)) {
    Light light;
    light.type = LightType::Directional;
    light.direction = direction;
    light.color = color;
    return light;
}

Vec3Of<float> of(const glm::vec3& v) { return {v.x, v.y, v.z}; }

TEST(LightDirection, PointLightIsTheUnitVectorFromThePointToTheLight) {
    const Light light = pointLight({2.0f, 6.0f, -2.0f});
    // Straight below the light: straight up.
    const Vec3Of<float> up = directionToLight(light, of({2.0f, 1.0f, -2.0f}));
    EXPECT_EQ(up.x, 0.0f);
    EXPECT_EQ(up.y, 1.0f);
    EXPECT_EQ(up.z, 0.0f);
    // (3, 4, 0) away along x and y: (3/5, 4/5, 0).
    const Vec3Of<float> d = directionToLight(light, of({-1.0f, 2.0f, -2.0f}));
    EXPECT_NEAR(d.x, 0.6f, 1e-7f);
    EXPECT_NEAR(d.y, 0.8f, 1e-7f);
    EXPECT_EQ(d.z, 0.0f);
    // A general point against double precision.
    const glm::vec3 p(0.3f, -1.7f, 4.1f);
    const glm::dvec3 expected = glm::normalize(glm::dvec3(light.position) - glm::dvec3(p));
    const Vec3Of<float> got = directionToLight(light, of(p));
    EXPECT_NEAR(got.x, expected.x, 1e-7);
    EXPECT_NEAR(got.y, expected.y, 1e-7);
    EXPECT_NEAR(got.z, expected.z, 1e-7);
    // Light::directionTo is the same function.
    EXPECT_EQ(light.directionTo(p), glm::vec3(got.x, got.y, got.z));
}

TEST(LightDirection, DirectionalLightIsMinusItsDirectionEverywhere) {
    const Light light = directionalLight(glm::normalize(glm::vec3(1.0f, -2.0f, 0.5f)));
    for (const glm::vec3& p : {glm::vec3(0.0f), glm::vec3(5.0f, -3.0f, 100.0f)}) {
        const Vec3Of<float> got = directionToLight(light, of(p));
        EXPECT_EQ(got.x, -light.direction.x);
        EXPECT_EQ(got.y, -light.direction.y);
        EXPECT_EQ(got.z, -light.direction.z);
        EXPECT_EQ(light.directionTo(p), -light.direction);
    }
}

TEST(ShadeSurface, IsAlbedoTimesAmbientPlusEachLightsCosine) {
    // Normal +y; a point light straight above (cosine 1), a directional light at 60° from the
    // normal (cosine 1/2) and one from below (cosine clamped to 0).
    const Light lights[] = {
        pointLight({0.0f, 10.0f, 0.0f}, {0.5f, 0.25f, 1.0f}),
        directionalLight(glm::normalize(glm::vec3(-std::sqrt(3.0f), -1.0f, 0.0f)),
                         {1.0f, 1.0f, 0.0f}),
        directionalLight({0.0f, 1.0f, 0.0f}, {9.0f, 9.0f, 9.0f}),
    };
    const glm::vec3 ambient(0.125f);
    const Vec3Of<float> c = shadeSurface(of({0.5f, 1.0f, 0.25f}), of({0.0f, 1.0f, 0.0f}),
                                         of({0.0f, 0.0f, 0.0f}), ambient, lights);
    EXPECT_NEAR(c.x, 0.5f * (0.125f + 0.5f + 0.5f), 1e-6f);
    EXPECT_NEAR(c.y, 1.0f * (0.125f + 0.25f + 0.5f), 1e-6f);
    EXPECT_NEAR(c.z, 0.25f * (0.125f + 1.0f + 0.0f), 1e-6f);
}

TEST(InterpolateNormal, WeighsTheVertexNormalsByTheBarycentricsAndRenormalises) {
    const Vec3Of<float> n0{1.0f, 0.0f, 0.0f}, n1{0.0f, 1.0f, 0.0f}, n2{0.0f, 0.0f, 1.0f};
    const Vec3Of<float> atV1 = interpolateNormal(n0, n1, n2, 1.0f, 0.0f);
    EXPECT_EQ(atV1.y, 1.0f);
    // (0.5, 0.25, 0.25) / |.| = (2, 1, 1) / sqrt(6).
    const Vec3Of<float> n = interpolateNormal(n0, n1, n2, 0.25f, 0.25f);
    EXPECT_NEAR(n.x, 2.0 / std::sqrt(6.0), 1e-7);
    EXPECT_NEAR(n.y, 1.0 / std::sqrt(6.0), 1e-7);
    EXPECT_NEAR(n.z, 1.0 / std::sqrt(6.0), 1e-7);
}

}  // namespace
}  // namespace stencilref::scenes
