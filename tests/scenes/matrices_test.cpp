// The D3DX matrices against independent facts: hand-computed matrices, geometric identities and
// the line-plane intersection worked out directly.

#include <cmath>
#include <random>

#include <gtest/gtest.h>
#include <glm/gtc/type_ptr.hpp>

#include "scenes/matrices.h"
#include "scenes/scenes.h"

namespace stencilref::scenes {
namespace {

void expectMatrixNear(const glm::mat4& actual, const float (&rowMajor)[4][4],
                      float tolerance = 1e-5f) {
    // rowMajor[r][c] is the column-vector matrix's row r, column c; GLM stores m[c][r].
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            EXPECT_NEAR(actual[c][r], rowMajor[r][c], tolerance) << "row " << r << " column " << c;
}

glm::vec3 apply(const glm::mat4& m, const glm::vec3& p) {
    const glm::vec4 h = m * glm::vec4(p, 1.0f);
    return glm::vec3(h) / h.w;
}

TEST(ReflectMatrix, AboutXzPlaneNegatesY) {
    const float expected[4][4] = {{1, 0, 0, 0}, {0, -1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    expectMatrixNear(reflect({0, 1, 0, 0}), expected);
}

TEST(ReflectMatrix, AboutPlaneXEquals2MapsXTo4MinusX) {
    // Plane x - 2 = 0, given unnormalised as 2x - 4 = 0: x' = 4 - x.
    const float expected[4][4] = {{-1, 0, 0, 4}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    expectMatrixNear(reflect({2, 0, 0, -4}), expected);
}

TEST(ReflectMatrix, AboutDiagonalPlaneSwapsAndNegatesYZ) {
    // n = (0, 1, 1)/sqrt2: I - 2 n n^T = [[1,0,0],[0,0,-1],[0,-1,0]].
    const float expected[4][4] = {{1, 0, 0, 0}, {0, 0, -1, 0}, {0, -1, 0, 0}, {0, 0, 0, 1}};
    expectMatrixNear(reflect({0, 1, 1, 0}), expected);
}

TEST(ReflectMatrix, IsAnInvolutionWithDeterminantMinusOneThatFixesThePlane) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(-3.0f, 3.0f);
    for (int i = 0; i < 50; ++i) {
        const glm::vec4 plane(u(rng), u(rng), u(rng) + 4.0f, u(rng));
        const glm::mat4 r = reflect(plane);
        const glm::mat4 rr = r * r;
        for (int c = 0; c < 4; ++c)
            for (int k = 0; k < 4; ++k) EXPECT_NEAR(rr[c][k], c == k ? 1.0f : 0.0f, 1e-5f);
        EXPECT_NEAR(glm::determinant(r), -1.0f, 1e-5f);
        // A point on the plane: the foot of the origin's perpendicular, plus an in-plane offset.
        const glm::vec3 n = glm::normalize(glm::vec3(plane));
        const float d = plane.w / glm::length(glm::vec3(plane));
        const glm::vec3 tangent = glm::normalize(glm::cross(n, glm::vec3(0.3f, 0.5f, 0.7f)));
        const glm::vec3 onPlane = -d * n + 1.5f * tangent;
        const glm::vec3 fixed = apply(r, onPlane);
        EXPECT_NEAR(glm::distance(fixed, onPlane), 0.0f, 1e-4f);
        // A point at signed distance 2 lands at signed distance -2, along the normal.
        const glm::vec3 off = onPlane + 2.0f * n;
        EXPECT_NEAR(glm::distance(apply(r, off), onPlane - 2.0f * n), 0.0f, 1e-4f);
    }
}

TEST(ShadowMatrix, PointLightAboveGroundHandComputed) {
    // Plane y = 0, light at (0, 4, 0): D = P.L = 4; M = 4 I - L P^T.
    const float expected[4][4] = {{4, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 4, 0}, {0, -1, 0, 4}};
    const glm::mat4 m = shadow({0, 4, 0, 1}, {0, 1, 0, 0});
    expectMatrixNear(m, expected);
    // (1, 2, 0): the line from (0, 4, 0) through it meets y = 0 at (2, 0, 0); w = 4 - 2 = 2.
    const glm::vec4 h = m * glm::vec4(1, 2, 0, 1);
    EXPECT_FLOAT_EQ(h.w, 2.0f);
    EXPECT_NEAR(glm::distance(glm::vec3(h) / h.w, glm::vec3(2, 0, 0)), 0.0f, 1e-6f);
}

TEST(ShadowMatrix, DirectionalLightFromAboveDropsY) {
    // Light towards +y (it travels -y); plane y = 0: D = 1, M = I - L P^T zeroes row y.
    const float expected[4][4] = {{1, 0, 0, 0}, {0, 0, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
    const glm::mat4 m = shadow({0, 1, 0, 0}, {0, 1, 0, 0});
    expectMatrixNear(m, expected);
    EXPECT_NEAR(glm::distance(apply(m, {3, 5, 7}), glm::vec3(3, 0, 7)), 0.0f, 1e-6f);
}

TEST(ShadowMatrix, UnnormalisedPlaneOffOriginHandComputed) {
    // Plane 2y - 2 = 0 (y = 1) normalises to (0, 1, 0, -1); light (1, 3, 0, 1): D = 3 - 1 = 2.
    // M[r][c] = 2 δrc - L_r P_c with P = (0, 1, 0, -1).
    const float expected[4][4] = {{2, -1, 0, 1}, {0, -1, 0, 3}, {0, 0, 2, 0}, {0, -1, 0, 3}};
    const glm::mat4 m = shadow({1, 3, 0, 1}, {0, 2, 0, -2});
    expectMatrixNear(m, expected);
    // (2, 2, 0) is halfway from the light to the plane along (1, -1, 0): it lands on (3, 1, 0).
    EXPECT_NEAR(glm::distance(apply(m, {2, 2, 0}), glm::vec3(3, 1, 0)), 0.0f, 1e-5f);
}

TEST(ShadowMatrix, MemoryMatchesD3dxRowVectorLayout) {
    // D3DX (row vectors): M[i][j] = D δij - P_i L_j, stored row-major. GLM stores columns: the same
    // 16 floats in the same order.
    const glm::vec4 light(1.5f, 4.0f, -2.0f, 1.0f);
    const glm::vec4 plane = normalizePlane({0.2f, 1.0f, 0.1f, -0.3f});
    const float d = glm::dot(plane, light);
    const glm::mat4 m = shadow(light, plane);
    const float* memory = glm::value_ptr(m);
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j)
            EXPECT_NEAR(memory[4 * i + j], (i == j ? d : 0.0f) - plane[i] * light[j], 1e-5f);
}

TEST(ShadowMatrix, MapsCasterAlongLightRayOntoThePlane) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    for (int i = 0; i < 200; ++i) {
        // Planes off the origin, unnormalised; lights on the positive side.
        const glm::vec3 n = glm::normalize(glm::vec3(u(rng), 2.0f + u(rng), u(rng)));
        const float scale = 0.5f + std::abs(u(rng)) * 3.0f;
        const float d = u(rng) * 2.0f;
        const glm::vec4 plane = glm::vec4(n, d) * scale;
        const glm::vec3 onPlane = -d * n;
        const bool point = i % 2 == 0;
        const glm::vec3 lightPos = onPlane + n * (6.0f + u(rng)) + glm::vec3(u(rng), 0, u(rng));
        const glm::vec3 towards = glm::normalize(n + 0.4f * glm::vec3(u(rng), 0.0f, u(rng)));
        const glm::vec4 light = point ? glm::vec4(lightPos, 1.0f) : glm::vec4(towards, 0.0f);
        // A caster point between the plane and the light.
        const glm::vec3 v = onPlane + n * (1.0f + std::abs(u(rng)) * 2.0f) +
                            glm::vec3(u(rng), u(rng), u(rng)) * 0.5f;
        const glm::mat4 m = shadow(light, plane);
        const glm::vec3 s = apply(m, v);
        // Independent: intersect the ray from v away from the light with the plane directly.
        const glm::vec3 dir = point ? v - lightPos : -towards;
        const float t = -(glm::dot(n, v) + d) / glm::dot(n, dir);
        const glm::vec3 expected = v + t * dir;
        EXPECT_NEAR(glm::distance(s, expected), 0.0f, 1e-3f) << "case " << i;
        // Points on the plane map to themselves.
        EXPECT_NEAR(glm::distance(apply(m, onPlane), onPlane), 0.0f, 1e-4f);
    }
}

TEST(ShadowMatrix, WIsPositiveNearerThePlaneThanTheLightAndNegativeBeyond) {
    const glm::vec4 plane(0, 1, 0, 0);
    const glm::vec4 light(0, 4, 0, 1);
    const glm::mat4 m = shadow(light, plane);
    EXPECT_GT((m * glm::vec4(0.5f, 1.0f, 0, 1)).w, 0.0f);           // between plane and light
    EXPECT_GT((m * glm::vec4(0.5f, -1.0f, 0, 1)).w, 0.0f);          // below the plane
    EXPECT_NEAR((m * glm::vec4(2.0f, 4.0f, 0, 1)).w, 0.0f, 1e-6f);  // at the light's height
    EXPECT_LT((m * glm::vec4(0.5f, 5.0f, 0, 1)).w, 0.0f);           // beyond the light
    // w' = P.L - P.v exactly.
    EXPECT_FLOAT_EQ((m * glm::vec4(0.3f, 2.5f, 0.1f, 1)).w, 4.0f - 2.5f);
    // A plane facing away from the light negates the matrix.
    const glm::mat4 flipped = shadow(light, -plane);
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) EXPECT_FLOAT_EQ(flipped[c][r], -m[c][r]);
}

TEST(ShadowMatrix, OrientTowardsPutsTheLightOnThePositiveSide) {
    const glm::vec4 down(0, -2, 0, 0);
    const glm::vec4 light(0, 3, 0, 1);
    const glm::vec4 oriented = orientTowards(down, light);
    EXPECT_FLOAT_EQ(oriented.y, 1.0f);
    EXPECT_GT(glm::dot(oriented, light), 0.0f);
    EXPECT_FLOAT_EQ(lightSide(down, light), -3.0f);
    EXPECT_FLOAT_EQ(orientTowards({0, 1, 0, 0}, light).y, 1.0f);
}

TEST(LightVector, SceneDirectionIsNegatedIntoTheLightVector) {
    Light sun;
    sun.type = LightType::Directional;
    sun.direction = glm::normalize(glm::vec3(1, -2, 0));
    const glm::vec4 l = sun.homogeneous();
    EXPECT_FLOAT_EQ(l.w, 0.0f);
    EXPECT_NEAR(glm::distance(glm::vec3(l), -sun.direction), 0.0f, 1e-7f);
    Light bulb;
    bulb.position = {1, 2, 3};
    EXPECT_EQ(bulb.homogeneous(), glm::vec4(1, 2, 3, 1));
}

}  // namespace
}  // namespace stencilref::scenes
