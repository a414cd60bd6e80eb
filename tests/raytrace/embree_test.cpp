// The Embree conventions the ray tracer relies on, checked on the Embree this build links, and
// the private ray set-up helpers against numbers worked out by hand.

#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include "raytrace/detail/embree.h"
#include "scenes/scenes.h"

namespace stencilref::raytrace {
namespace {

/// One triangle (0,0,0), (1,0,0), (0,1,0): counter-clockwise seen from +z.
struct OneTriangle {
    RTCDevice device = rtcNewDevice(nullptr);
    RTCScene scene = rtcNewScene(device);
    OneTriangle() {
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, 3));
        const float positions[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
        for (int i = 0; i < 9; ++i) v[i] = positions[i];
        auto* index = static_cast<unsigned*>(
            rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, 1));
        index[0] = 0;
        index[1] = 1;
        index[2] = 2;
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
        rtcCommitScene(scene);
    }
    ~OneTriangle() {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
    }
    RTCRayHit shoot(float x, float y, float z, float dz) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh{};
        detail::setRayHit(rh, {x, y, z}, {0.0f, 0.0f, dz}, 0.0f, 100.0f, ~0u, 0);
        rtcIntersect1(scene, &context, &rh);
        return rh;
    }
};

TEST(EmbreeConventions, GeometricNormalIsTheCounterClockwiseFrontNormal) {
    OneTriangle t;
    const RTCRayHit fromFront = t.shoot(0.2f, 0.2f, 1.0f, -1.0f);
    ASSERT_EQ(fromFront.hit.geomID, 0u);
    // Ng = cross(v1 - v0, v2 - v0) = +z (not normalised in general; here unit).
    EXPECT_GT(fromFront.hit.Ng_z, 0.0f);
    EXPECT_EQ(fromFront.hit.Ng_x, 0.0f);
    // The front face is seen when dot(Ng, dir) < 0.
    EXPECT_LT(fromFront.hit.Ng_z * -1.0f, 0.0f);
    const RTCRayHit fromBack = t.shoot(0.2f, 0.2f, -1.0f, 1.0f);
    ASSERT_EQ(fromBack.hit.geomID, 0u);  // no culling compiled in: back faces are reported
    EXPECT_GT(fromBack.hit.Ng_z * 1.0f, 0.0f);
}

TEST(EmbreeConventions, BarycentricUWeightsV1AndVWeightsV2) {
    OneTriangle t;
    const RTCRayHit rh = t.shoot(0.25f, 0.125f, 1.0f, -1.0f);
    ASSERT_EQ(rh.hit.geomID, 0u);
    EXPECT_NEAR(rh.hit.u, 0.25f, 1e-6f);   // v1 = (1, 0, 0)
    EXPECT_NEAR(rh.hit.v, 0.125f, 1e-6f);  // v2 = (0, 1, 0)
}

TEST(TilePixel, VisitsEveryPixelOfATileOnceInFourByFourBlocks) {
    bool seen[detail::kTilePixels] = {};
    for (int i = 0; i < detail::kTilePixels; ++i) {
        const glm::ivec2 p = detail::tilePixel(i);
        ASSERT_GE(p.x, 0);
        ASSERT_LT(p.x, detail::kTileSize);
        ASSERT_GE(p.y, 0);
        ASSERT_LT(p.y, detail::kTileSize);
        const int index = p.y * detail::kTileSize + p.x;
        EXPECT_FALSE(seen[index]);
        seen[index] = true;
        // The first 16 rays are the top-left 4 x 4 block.
        if (i < 16) {
            EXPECT_TRUE(p.x < 4 && p.y < 4);
        }
    }
}

TEST(CountLayers, MergesHitsWithinEpsilonAndCountsSurfaces) {
    detail::LayerRecord record;
    record.hits[0] = {2.0f, 0, 1};
    record.hits[1] = {1.0f, 0, 2};
    record.hits[2] = {1.0f + 1e-7f, 0, 3};  // the same surface across an edge
    record.hits[3] = {3.0f, 1, 0};
    record.count = 4;
    EXPECT_EQ(detail::countLayers(record, 1e-5f), 3);
    detail::LayerRecord empty;
    EXPECT_EQ(detail::countLayers(empty, 1e-5f), 0);
}

TEST(VirtualRay, StartsAtTheReflectedEyeAndKeepsOnlyTheWorldInFrontOfTheMirror) {
    // Mirror plane z = 3 facing -z: n = (0, 0, -1), d = 3.
    const glm::vec3 n(0.0f, 0.0f, -1.0f);
    const float d = 3.0f;
    const detail::VirtualRay ray =
        detail::virtualRay({0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, 1.0f}, n, d, 0.05f, 1000.0f);
    EXPECT_FLOAT_EQ(ray.org.z, 6.0f);
    EXPECT_FLOAT_EQ(ray.dir.z, -1.0f);
    EXPECT_FLOAT_EQ(ray.segment.tnear, 3.0f);  // where it crosses the mirror plane
    EXPECT_FLOAT_EQ(ray.segment.tfar, 1000.0f);
    // Looking away from the mirror: nothing in front of it lies on the virtual ray.
    const detail::VirtualRay away =
        detail::virtualRay({0.0f, 1.0f, 0.0f}, {0.0f, 0.0f, -1.0f}, n, d, 0.05f, 1000.0f);
    EXPECT_TRUE(away.segment.empty());
}

}  // namespace
}  // namespace stencilref::raytrace
