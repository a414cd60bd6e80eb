// The camera's rays agree with GL's projection, and the shared sample offsets are as documented.

#include <cmath>
#include <set>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "scenes/scenes.h"

namespace stencilref::scenes {
namespace {

Camera testCamera() {
    Camera c;
    c.eye = {1, 2, -5};
    c.target = {0, 0.5f, 1};
    c.fovYDeg = 60;
    c.width = 200;
    c.height = 100;
    return c;
}

TEST(Camera, RightIsForwardCrossUpAsGlmLookAt) {
    Camera c;
    c.eye = {0, 0, 0};
    c.target = {0, 0, -1};  // looking down -z, the GL default
    EXPECT_NEAR(glm::distance(c.right(), glm::vec3(1, 0, 0)), 0.0f, 1e-6f);
    EXPECT_NEAR(glm::distance(c.trueUp(), glm::vec3(0, 1, 0)), 0.0f, 1e-6f);
}

TEST(Camera, CentreRayIsForwardAndTopEdgeIsHalfTheFieldOfView) {
    const Camera c = testCamera();
    EXPECT_NEAR(glm::distance(c.rayDirection(100, 50), c.forward()), 0.0f, 1e-6f);
    const glm::vec3 top = c.rayDirection(100, 0);
    EXPECT_NEAR(std::acos(glm::dot(top, c.forward())), glm::radians(30.0f), 1e-5f);
    EXPECT_GT(glm::dot(top, c.trueUp()), 0.0f);  // row 0 is the top
    EXPECT_GT(glm::dot(c.rayDirection(200, 50), c.right()), 0.0f);
}

TEST(Camera, RayThroughPixelProjectsBackToThatPixelWithGlMatrices) {
    const Camera c = testCamera();
    const glm::mat4 pv = c.projection() * c.view();
    for (float px : {0.5f, 37.25f, 199.5f})
        for (float py : {0.5f, 61.0f, 99.5f}) {
            const glm::vec3 p = c.eye + 7.0f * c.rayDirection(px, py);
            const glm::vec4 clip = pv * glm::vec4(p, 1.0f);
            const float x = (clip.x / clip.w * 0.5f + 0.5f) * float(c.width);
            const float y = (0.5f - clip.y / clip.w * 0.5f) * float(c.height);  // row 0 at the top
            EXPECT_NEAR(x, px, 1e-3f);
            EXPECT_NEAR(y, py, 1e-3f);
            // GL's clip w is the positive view depth.
            EXPECT_NEAR(clip.w, c.viewDepth(p), 1e-4f);
        }
}

TEST(CameraRays, DirectionIsThePixelUnprojectedThroughTheInverseGlMatrices) {
    // Independently of the camera's basis: the pixel's NDC point on the near and on the far
    // plane, taken back to the world by the double-precision inverse of P·V, spans the ray.
    const Camera c = testCamera();
    const glm::dmat4 pv = glm::dmat4(c.projection()) * glm::dmat4(c.view());
    const glm::dmat4 inverse = glm::inverse(pv);
    const CameraRays rays(c);
    for (float px : {0.0f, 0.5f, 37.25f, 199.5f, 200.0f})
        for (float py : {0.0f, 0.5f, 61.0f, 99.5f, 100.0f}) {
            const double ndcX = 2.0 * px / c.width - 1.0;
            const double ndcY = 1.0 - 2.0 * py / c.height;  // row 0 at the top
            const glm::dvec4 nearPoint = inverse * glm::dvec4(ndcX, ndcY, -1.0, 1.0);
            const glm::dvec4 farPoint = inverse * glm::dvec4(ndcX, ndcY, 1.0, 1.0);
            const glm::dvec3 expected = glm::normalize(glm::dvec3(farPoint) / farPoint.w -
                                                       glm::dvec3(nearPoint) / nearPoint.w);
            const glm::vec3 got = rays.direction(px, py);
            EXPECT_NEAR(glm::length(glm::dvec3(got)), 1.0, 1e-6);
            EXPECT_NEAR(glm::distance(glm::dvec3(got), expected), 0.0, 2e-6) << px << "," << py;
            // Camera::rayDirection is the same ray, bit for bit.
            EXPECT_EQ(c.rayDirection(px, py), got) << px << "," << py;
        }
    EXPECT_EQ(rays.forward(), c.forward());
}

TEST(CameraRays, AxisAlignedCameraGivesTheHandComputedDirections) {
    // Looking down -z from the origin with a 90° field of view: tan(45°) = 1, so the image
    // plane at distance 1 spans y in [-1, 1] and x in [-aspect, aspect] (here 2).
    Camera c;
    c.eye = {0, 0, 0};
    c.target = {0, 0, -1};
    c.fovYDeg = 90;
    c.width = 40;
    c.height = 20;
    const CameraRays rays(c);
    const auto expectDirection = [&](float px, float py, glm::dvec3 unnormalised) {
        const glm::dvec3 expected = glm::normalize(unnormalised);
        EXPECT_NEAR(glm::distance(glm::dvec3(rays.direction(px, py)), expected), 0.0, 1e-6)
            << px << "," << py;
    };
    expectDirection(20, 10, {0, 0, -1});   // the centre
    expectDirection(0, 0, {-2, 1, -1});    // the top left corner
    expectDirection(40, 20, {2, -1, -1});  // the bottom right corner
    expectDirection(30, 5, {1, 0.5, -1});
}

TEST(SampleOffsets, OneSampleIsThePixelCentre) {
    const auto offsets = sampleOffsets(1);
    ASSERT_EQ(offsets.size(), 1u);
    EXPECT_EQ(offsets[0], glm::vec2(0.5f, 0.5f));
}

TEST(SampleOffsets, AreDistinctInsideThePixelAndStartAtTheCentre) {
    const auto offsets = sampleOffsets(64);
    ASSERT_EQ(offsets.size(), 64u);
    EXPECT_EQ(offsets[0], glm::vec2(0.5f, 0.5f));
    std::set<std::pair<float, float>> seen;
    glm::vec2 mean(0.0f);
    for (const glm::vec2& o : offsets) {
        EXPECT_GE(o.x, 0.0f);
        EXPECT_LT(o.x, 1.0f);
        EXPECT_GE(o.y, 0.0f);
        EXPECT_LT(o.y, 1.0f);
        seen.insert({o.x, o.y});
        mean += o / 64.0f;
    }
    EXPECT_EQ(seen.size(), 64u);
    // A low-discrepancy set is centred: its mean is near the pixel centre.
    EXPECT_NEAR(mean.x, 0.5f, 0.03f);
    EXPECT_NEAR(mean.y, 0.5f, 0.03f);
    // Prefixes agree: 4 samples are the first 4 of 64.
    const auto four = sampleOffsets(4);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(four[std::size_t(i)], offsets[std::size_t(i)]);
}

}  // namespace
}  // namespace stencilref::scenes
