// Facts about the ray tracer's images, each checked against numbers worked out here
// independently (analytic ray-plane and ray-box intersections, the camera projection, the
// shading formula of docs/architecture.md, GL's texel rules), never against its own output.
// Images are small (these also run under ASan + UBSan); a failing test writes what it
// rendered to STENCILREF_TEST_OUTPUT_DIR.

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"
#include "raytrace/bench.h"
#include "raytrace/raytrace.h"
#include "scenes/matrices.h"
#include "scenes/meshes.h"
#include "scenes/scenes.h"
#include "tests/support/scene_builder.h"

namespace stencilref::raytrace {
namespace {

using scenes::Light;
using scenes::LightType;
using scenes::Mesh;
using scenes::Object;
using scenes::Scene;
using scenes::Transform;
using testing::addMaterial;
using testing::addObject;
using testing::saveIfFailed;

constexpr float kInf = std::numeric_limits<float>::infinity();

/// A scene with a camera of width × height and one grey default material.
Scene makeScene(int width, int height) {
    Scene scene;
    scene.camera.width = width;
    scene.camera.height = height;
    scene.materials.push_back(scenes::defaultMaterial());
    return scene;
}

/// finishObject on every object, then the scene checks loadScene makes.
void finish(Scene& scene) {
    for (std::size_t i = 0; i < scene.objects.size(); ++i)
        scenes::finishObject(scene.objects[i], "test", "/objects/" + std::to_string(i));
    scenes::validateScene(scene, "test");
}

float at(const Image& image, const char* channel, int x, int y) {
    return image.at(*image.findChannel(channel), x, y);
}

glm::vec3 rgb(const Image& image, int x, int y) {
    return {image.at(0, x, y), image.at(1, x, y), image.at(2, x, y)};
}

/// Ray/axis-aligned box slab test in double: the entry distance in (tmin, tmax), or nullopt.
std::optional<double> hitBox(glm::dvec3 org, glm::dvec3 dir, glm::dvec3 lo, glm::dvec3 hi,
                             double tmin, double tmax) {
    for (int a = 0; a < 3; ++a) {
        if (dir[a] == 0.0) {
            if (org[a] < lo[a] || org[a] > hi[a]) return std::nullopt;
            continue;
        }
        double t0 = (lo[a] - org[a]) / dir[a];
        double t1 = (hi[a] - org[a]) / dir[a];
        if (t0 > t1) std::swap(t0, t1);
        tmin = std::max(tmin, t0);
        tmax = std::min(tmax, t1);
        if (tmin > tmax) return std::nullopt;
    }
    return tmin;
}

/// The pixel (column, row; row 0 at the top) whose area contains world point p.
glm::ivec2 projectToPixel(const scenes::Camera& camera, const glm::vec3& p) {
    const glm::vec4 clip = camera.projection() * camera.view() * glm::vec4(p, 1.0f);
    const glm::vec2 ndc = glm::vec2(clip) / clip.w;
    return {int(std::floor((ndc.x + 1.0f) * 0.5f * float(camera.width))),
            int(std::floor((1.0f - ndc.y) * 0.5f * float(camera.height)))};
}

TEST(RayTracer, ShadowMaskIsTheBoxsProjectionFromThePointLight) {
    Scene scene = makeScene(96, 72);
    scene.camera.eye = {0.0f, 6.0f, -5.0f};
    scene.camera.target = {0.5f, 0.0f, 0.5f};
    const glm::vec3 light(-3.0f, 5.0f, 2.0f);  // the shadow falls to the right of the box
    scene.lights.push_back({LightType::Point, light, {0, -1, 0}, glm::vec3(1.0f)});
    scene.shadow = scenes::ShadowSettings{0, 0.5f};
    Object& ground = addObject(scene, "ground", scenes::makeGrid({10, 10}, {4, 4}), 0, {});
    ground.receiver = true;
    ground.castsShadow = false;
    const glm::vec3 boxCentre(0.0f, 1.5f, 0.5f);
    addObject(scene, "box", scenes::makeBox(glm::vec3(1.0f)), 0, {glm::vec3(1.0f), {}, boxCentre});
    finish(scene);

    const Image image = trace(scene, {});
    const glm::dvec3 lo = glm::dvec3(boxCentre) - 0.5, hi = glm::dvec3(boxCentre) + 0.5;
    // Expected per pixel: -1 not a ground pixel, else 0/1 in shadow, from the analytic scene.
    std::vector<int> expected(std::size_t(96 * 72), -1);
    const glm::dvec3 eye(scene.camera.eye);
    for (int y = 0; y < 72; ++y)
        for (int x = 0; x < 96; ++x) {
            const glm::dvec3 dir(scene.camera.rayDirection(float(x) + 0.5f, float(y) + 0.5f));
            if (dir.y >= 0.0) continue;
            const double tGround = -eye.y / dir.y;
            const glm::dvec3 p = eye + tGround * dir;
            if (std::abs(p.x) > 5.0 || std::abs(p.z) > 5.0) continue;
            if (hitBox(eye, dir, lo, hi, 0.0, tGround)) continue;  // the box hides the ground
            const glm::dvec3 toLight = glm::dvec3(light) - p;
            expected[std::size_t(y * 96 + x)] = hitBox(p, toLight, lo, hi, 1e-9, 1.0) ? 1 : 0;
        }
    int shadowPixels = 0, compared = 0;
    for (int y = 1; y < 71; ++y)
        for (int x = 1; x < 95; ++x) {
            const int e = expected[std::size_t(y * 96 + x)];
            if (e < 0) continue;
            bool boundary = false;  // a neighbour with another expectation: an edge pixel
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx)
                    boundary |= expected[std::size_t((y + dy) * 96 + x + dx)] != e;
            if (boundary) continue;
            ++compared;
            shadowPixels += e;
            EXPECT_EQ(at(image, aov::kShadow, x, y), float(e)) << "pixel " << x << "," << y;
            EXPECT_EQ(at(image, aov::kReceiver, x, y), 1.0f);
            EXPECT_EQ(at(image, aov::kObjectId, x, y), 1.0f);
        }
    EXPECT_GT(shadowPixels, 100);
    EXPECT_GT(compared, 3000);
    saveIfFailed(image);
}

TEST(RayTracer, ShadedColourEqualsTheFormulaAtChosenPixels) {
    Scene scene = makeScene(48, 36);
    scene.camera.eye = {0.2f, 0.3f, -3.0f};
    scene.camera.target = {0.0f, 0.0f, 2.0f};
    scene.ambient = {0.1f, 0.15f, 0.2f};
    const glm::vec3 pointPos(1.0f, 2.0f, -1.0f);
    const glm::vec3 sunDir = glm::normalize(glm::vec3(0.3f, -1.0f, 0.5f));
    scene.lights.push_back({LightType::Point, pointPos, {0, -1, 0}, {0.9f, 0.8f, 0.7f}});
    scene.lights.push_back({LightType::Directional, {}, sunDir, {0.2f, 0.3f, 0.4f}});
    const glm::vec3 albedo(0.5f, 0.6f, 0.7f);
    const int material = addMaterial(scene, albedo);
    // A 6 x 6 wall at z = 2 facing -z (towards the camera).
    addObject(scene, "wall", scenes::makeQuad({6, 6}), material,
              {glm::vec3(1.0f), {0, 180, 0}, {0, 0, 2}});
    finish(scene);
    const Image image = trace(scene, {});
    const glm::vec3 n(0.0f, 0.0f, -1.0f);
    for (const glm::ivec2 px :
         {glm::ivec2(3, 4), glm::ivec2(24, 18), glm::ivec2(40, 30), glm::ivec2(10, 33)}) {
        const glm::vec3 dir = scene.camera.rayDirection(float(px.x) + 0.5f, float(px.y) + 0.5f);
        const float t = (2.0f - scene.camera.eye.z) / dir.z;
        const glm::vec3 p = scene.camera.eye + t * dir;
        const glm::vec3 l0 = glm::normalize(pointPos - p);
        const glm::vec3 l1 = -sunDir;
        const glm::vec3 expected =
            albedo * (scene.ambient + scene.lights[0].color * std::max(0.0f, glm::dot(n, l0)) +
                      scene.lights[1].color * std::max(0.0f, glm::dot(n, l1)));
        const glm::vec3 got = rgb(image, px.x, px.y);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected[c], 2e-5f) << px.x << "," << px.y;
        EXPECT_NEAR(at(image, aov::kZ, px.x, px.y),
                    glm::dot(p - scene.camera.eye, scene.camera.forward()), 1e-4f);
    }
    saveIfFailed(image);
}

/// A 4 x 4 texture whose texel (s, t) has colour (s / 4 + 0.1, t / 4 + 0.1, 0.5); row t = 0 is
/// the bottom (v = 0) row.
std::shared_ptr<scenes::Texture> makeTestTexture() {
    auto texture = std::make_shared<scenes::Texture>();
    texture->width = 4;
    texture->height = 4;
    for (int t = 0; t < 4; ++t)
        for (int s = 0; s < 4; ++s)
            texture->texels.push_back({float(s) / 4.0f + 0.1f, float(t) / 4.0f + 0.1f, 0.5f});
    return texture;
}

TEST(RayTracer, TexturedQuadSamplesTheTexelGlRulesName) {
    for (const scenes::Filter filter : {scenes::Filter::Nearest, scenes::Filter::Bilinear}) {
        Scene scene = makeScene(40, 40);
        scene.camera.eye = {0.0f, 0.0f, 3.0f};
        scene.camera.target = {0.0f, 0.0f, 0.0f};
        scene.camera.fovYDeg = 40.0f;
        scene.ambient = glm::vec3(1.0f);  // no lights: colour = albedo · texture
        scenes::Material m;
        m.name = "tex";
        m.albedo = glm::vec3(1.0f);
        m.texture = makeTestTexture();
        m.filter = filter;
        m.wrap = scenes::Wrap::Clamp;
        scene.materials.push_back(m);
        // The quad's front is +z, facing the camera; uv (0, 0) at (-1, -1), (1, 1) at (1, 1).
        addObject(scene, "quad", scenes::makeQuad({2, 2}), 1, {});
        finish(scene);
        const Image image = trace(scene, {});
        int checked = 0;
        for (int y = 0; y < 40; y += 3)
            for (int x = 0; x < 40; x += 3) {
                const glm::vec3 dir = scene.camera.rayDirection(float(x) + 0.5f, float(y) + 0.5f);
                const float t = -scene.camera.eye.z / dir.z;
                const glm::vec3 p = scene.camera.eye + t * dir;
                if (std::abs(p.x) > 0.98f || std::abs(p.y) > 0.98f) continue;
                const glm::vec2 uv((p.x + 1.0f) * 0.5f, (p.y + 1.0f) * 0.5f);
                glm::vec3 expected;
                if (filter == scenes::Filter::Nearest) {
                    const glm::vec2 st = uv * 4.0f;
                    // Skip samples within 0.01 texel of a texel border (float noise decides).
                    if (std::abs(st.x - std::round(st.x)) < 0.01f ||
                        std::abs(st.y - std::round(st.y)) < 0.01f)
                        continue;
                    const int s = std::clamp(int(std::floor(st.x)), 0, 3);
                    const int tt = std::clamp(int(std::floor(st.y)), 0, 3);
                    expected = {float(s) / 4.0f + 0.1f, float(tt) / 4.0f + 0.1f, 0.5f};
                } else {
                    // Bilinear on this texture is linear in s and t between texel centres,
                    // clamped at the edge texels: value(s) = clamp(uN - 0.5, 0, 3) / 4 + 0.1.
                    const float s = std::clamp(uv.x * 4.0f - 0.5f, 0.0f, 3.0f);
                    const float tt = std::clamp(uv.y * 4.0f - 0.5f, 0.0f, 3.0f);
                    expected = {s / 4.0f + 0.1f, tt / 4.0f + 0.1f, 0.5f};
                }
                const glm::vec3 got = rgb(image, x, y);
                for (int c = 0; c < 3; ++c)
                    EXPECT_NEAR(got[c], expected[c], 1e-3f)
                        << (filter == scenes::Filter::Nearest ? "nearest" : "bilinear") << " at "
                        << x << "," << y << " uv " << uv.x << "," << uv.y;
                ++checked;
            }
        EXPECT_GT(checked, 40);
        saveIfFailed(image);
    }
}

TEST(RayTracer, PointReflectedInAMirrorLandsOnThePixelReflectAndTheCameraPredict) {
    Scene scene = makeScene(80, 60);
    scene.camera.eye = {0.0f, 1.5f, -3.0f};
    scene.camera.target = {0.0f, 1.3f, 3.0f};
    scene.lights.push_back({LightType::Point, {0, 5, -2}, {0, -1, 0}, glm::vec3(1.0f)});
    Object& mirror = addObject(scene, "mirror", scenes::makeQuad({4, 3}), 0,
                               {glm::vec3(1.0f), {0, 180, 0}, {0, 1.5f, 3}});
    mirror.mirror = true;
    mirror.castsShadow = false;
    const glm::vec3 centre(0.7f, 1.0f, 1.0f);
    addObject(scene, "ball", scenes::makeSphere(0.15f, 24), 0, {glm::vec3(1.0f), {}, centre});
    finish(scene);
    const Image image = trace(scene, {});

    const glm::vec3 virtualCentre =
        glm::vec3(scenes::reflect(scene.objects[0].plane) * glm::vec4(centre, 1.0f));
    const glm::ivec2 reflected = projectToPixel(scene.camera, virtualCentre);
    ASSERT_GE(reflected.x, 0);
    ASSERT_LT(reflected.x, 80);
    EXPECT_EQ(at(image, aov::kMirror, reflected.x, reflected.y), 1.0f);
    EXPECT_EQ(at(image, aov::kObjectId, reflected.x, reflected.y), 2.0f);
    EXPECT_EQ(at(image, aov::kBounces, reflected.x, reflected.y), 1.0f);
    // Unfolded depth: the virtual point's view depth, to within the ball's radius.
    EXPECT_NEAR(at(image, aov::kZ, reflected.x, reflected.y), scene.camera.viewDepth(virtualCentre),
                0.15f);
    const glm::ivec2 direct = projectToPixel(scene.camera, centre);
    EXPECT_EQ(at(image, aov::kMirror, direct.x, direct.y), 0.0f);
    EXPECT_EQ(at(image, aov::kObjectId, direct.x, direct.y), 2.0f);
    EXPECT_EQ(at(image, aov::kBounces, direct.x, direct.y), 0.0f);
    saveIfFailed(image);
}

/// Mirrors A (z = 2, facing -z) and B (z = -2, facing +z) with different albedos; the camera
/// between them at z = 0 looks at A; odd image size so the centre ray is exactly forward.
Scene makeFacingMirrors(float reflectance) {
    Scene scene = makeScene(33, 33);
    scene.camera.eye = {0.0f, 1.0f, 0.0f};
    scene.camera.target = {0.0f, 1.0f, 1.0f};
    scene.camera.fovYDeg = 30.0f;
    scene.ambient = glm::vec3(1.0f);
    const int red = addMaterial(scene, {0.9f, 0.1f, 0.1f});
    const int blue = addMaterial(scene, {0.1f, 0.1f, 0.9f});
    Object& a = addObject(scene, "A", scenes::makeQuad({8, 8}), red,
                          {glm::vec3(1.0f), {0, 180, 0}, {0, 1, 2}});
    a.mirror = true;
    a.reflectance = reflectance;
    a.castsShadow = false;
    Object& b =
        addObject(scene, "B", scenes::makeQuad({8, 8}), blue, {glm::vec3(1.0f), {}, {0, 1, -2}});
    b.mirror = true;
    b.reflectance = reflectance;
    b.castsShadow = false;
    finish(scene);
    return scene;
}

TEST(RayTracer, NestedReflectionsBetweenFacingMirrorsFollowMaxDepth) {
    const float r = 0.75f;
    const Scene scene = makeFacingMirrors(r);
    const glm::vec3 shadeA = scene.materials[1].albedo, shadeB = scene.materials[2].albedo;
    for (int maxDepth = 0; maxDepth <= 5; ++maxDepth) {
        TraceConfig config;
        config.maxDepth = maxDepth;
        const Image image = trace(scene, config);
        // The centre path alternates A, B, A, ...: after k reflections it has run 2 + 4k and
        // its budget is spent, so it ends on mirror k % 2 showing its surface.
        EXPECT_EQ(at(image, aov::kBounces, 16, 16), float(maxDepth));
        EXPECT_EQ(at(image, aov::kObjectId, 16, 16), float(maxDepth % 2 + 1));
        EXPECT_EQ(at(image, aov::kMirror, 16, 16), 1.0f);
        EXPECT_NEAR(at(image, aov::kZ, 16, 16), 2.0f + 4.0f * float(maxDepth), 1e-4f);
        glm::vec3 expected(0.0f);
        float weight = 1.0f;
        for (int k = 0; k < maxDepth; ++k) {
            expected += weight * (1.0f - r) * (k % 2 ? shadeB : shadeA);
            weight *= r;
        }
        expected += weight * (maxDepth % 2 ? shadeB : shadeA);
        const glm::vec3 got = rgb(image, 16, 16);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], expected[c], 1e-5f) << "depth " << maxDepth;
        saveIfFailed(image);
    }
}

TEST(RayTracer, APerfectMirrorShowsOnlyWhatItReflectsUntilTheBudgetIsSpent) {
    // Reflectance 1: no surface term along the way, so the centre pixel is exactly the shade of
    // the mirror where the budget ends (albedo x ambient 1, no lights).
    const Scene scene = makeFacingMirrors(1.0f);
    for (int maxDepth = 0; maxDepth <= 4; ++maxDepth) {
        TraceConfig config;
        config.maxDepth = maxDepth;
        const Image image = trace(scene, config);
        const glm::vec3 last = scene.materials[std::size_t(maxDepth % 2 + 1)].albedo;
        EXPECT_EQ(rgb(image, 16, 16), last) << "depth " << maxDepth;
        EXPECT_EQ(at(image, aov::kBounces, 16, 16), float(maxDepth));
    }
}

TEST(RayTracer, AMirrorSeenFromBehindIsInvisibleAndReflectsNothing) {
    Scene scene = makeScene(33, 33);
    scene.camera.eye = {0.0f, 1.0f, 3.5f};
    scene.camera.target = {0.0f, 1.0f, 0.0f};
    scene.lights.push_back({LightType::Point, {0, 5, 1}, {0, -1, 0}, glm::vec3(1.0f)});
    Object& a = addObject(scene, "A", scenes::makeQuad({8, 8}), 0,
                          {glm::vec3(1.0f), {0, 180, 0}, {0, 1, 2}});
    a.mirror = true;
    a.castsShadow = false;
    // In front of A's front face: seen through A's back.
    addObject(scene, "front ball", scenes::makeSphere(0.5f, 16), 0,
              {glm::vec3(1.0f), {}, {0, 1, 0}});
    // Behind the camera: only a reflection off A's back could show it.
    addObject(scene, "back ball", scenes::makeSphere(2.0f, 16), 0,
              {glm::vec3(1.0f), {}, {0, 1, 7}});
    finish(scene);
    const Image image = trace(scene, {});
    EXPECT_EQ(at(image, aov::kObjectId, 16, 16), 2.0f);
    for (int y = 0; y < 33; ++y)
        for (int x = 0; x < 33; ++x) {
            ASSERT_EQ(at(image, aov::kMirror, x, y), 0.0f) << x << "," << y;
            ASSERT_EQ(at(image, aov::kBounces, x, y), 0.0f) << x << "," << y;
            ASSERT_NE(at(image, aov::kObjectId, x, y), 1.0f) << x << "," << y;
            ASSERT_NE(at(image, aov::kObjectId, x, y), 3.0f) << x << "," << y;
        }
    saveIfFailed(image);
}

/// A camera low over the ground looking at the origin (odd size: the centre ray ends at the
/// origin), a directional light straight down, and boxes stacked over the origin.
Scene makeLayerScene(int boxes) {
    Scene scene = makeScene(41, 61);
    scene.camera.eye = {0.0f, 2.0f, -4.0f};
    scene.camera.target = {0.0f, 0.0f, 0.0f};
    scene.lights.push_back({LightType::Directional, {}, {0, -1, 0}, glm::vec3(1.0f)});
    scene.shadow = scenes::ShadowSettings{0, 0.5f};
    Object& ground = addObject(scene, "ground", scenes::makeGrid({10, 10}, {1, 1}), 0, {});
    ground.receiver = true;
    ground.castsShadow = false;
    for (int i = 0; i < boxes; ++i)
        addObject(scene, "box", scenes::makeBox({1.2f, 0.5f, 1.2f}), 0,
                  {glm::vec3(1.0f), {}, {0.0f, 1.0f + 0.8f * float(i), 0.0f}});
    finish(scene);
    return scene;
}

TEST(RayTracer, ShadowLayersCountTwoSurfacesPerClosedBox) {
    for (int boxes : {1, 2}) {
        const Scene scene = makeLayerScene(boxes);
        TraceConfig config;
        config.layers = true;
        const Image image = trace(scene, config);
        ASSERT_TRUE(image.hasChannel(aov::kShadowLayers));
        // The centre ray ends at the origin, whose shadow ray runs straight up through the
        // centres of the boxes' horizontal faces: on the diagonal each face is split along.
        EXPECT_EQ(at(image, aov::kObjectId, 20, 30), 1.0f);
        EXPECT_EQ(at(image, aov::kShadow, 20, 30), 1.0f);
        EXPECT_EQ(at(image, aov::kShadowLayers, 20, 30), float(2 * boxes));
        int inside = 0;
        for (int y = 1; y < 60; ++y)
            for (int x = 1; x < 40; ++x) {
                if (at(image, aov::kShadow, x, y) != 1.0f) continue;
                // Skip pixels next to the shadow's edge.
                if (!testing::isInterior(image, x, y, {aov::kShadow})) continue;
                ++inside;
                EXPECT_EQ(at(image, aov::kShadowLayers, x, y), float(2 * boxes)) << x << "," << y;
            }
        EXPECT_GT(inside, 20);
        saveIfFailed(image);
    }
}

TEST(RayTracer, WithoutLayersTheShadowLayersChannelIsAbsent) {
    const Image image = trace(makeLayerScene(1), {});
    EXPECT_FALSE(image.hasChannel(aov::kShadowLayers));
    EXPECT_EQ(image.metadata().at(aov::kMetaLayers), "off");
    EXPECT_EQ(image.metadata().at(aov::kMetaRenderer), "raytrace");
}

TEST(RayTracer, ShadowedReceiverShowsOneMinusAlphaOfItsLitColour) {
    Scene scene = makeLayerScene(1);
    scene.shadow->alpha = 0.3f;
    scene.ambient = glm::vec3(0.2f);
    const Image image = trace(scene, {});
    // Ground normal +y, light straight down: lit = 0.8 · (0.2 + 1) at every ground point.
    const float lit = 0.8f * (0.2f + 1.0f);
    EXPECT_NEAR(image.at(0, 20, 30), (1.0f - 0.3f) * lit, 1e-5f);
    EXPECT_NEAR(image.at(0, 20, 58), lit, 1e-5f);  // near the camera: lit ground
    EXPECT_EQ(at(image, aov::kShadow, 20, 58), 0.0f);
    saveIfFailed(image);
}

TEST(RayTracer, NearAndFarDropSurfacesByUnfoldedViewDepth) {
    Scene scene = makeFacingMirrors(1.0f);
    // The centre path's final surfaces lie at unfolded depths 2, 6, 10, ...; far = 8 keeps
    // the first reflection (6) and drops the second (10), which then shows the background.
    scene.camera.farClip = 8.0f;
    TraceConfig config;
    config.maxDepth = 1;
    Image image = trace(scene, config);
    EXPECT_EQ(at(image, aov::kObjectId, 16, 16), 2.0f);
    EXPECT_NEAR(at(image, aov::kZ, 16, 16), 6.0f, 1e-4f);
    config.maxDepth = 2;
    image = trace(scene, config);
    EXPECT_EQ(at(image, aov::kObjectId, 16, 16), 0.0f);
    EXPECT_EQ(at(image, aov::kBounces, 16, 16), 2.0f);
    EXPECT_EQ(at(image, aov::kZ, 16, 16), kInf);
    const glm::vec3 got = rgb(image, 16, 16);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], scene.background[c], 1e-6f);
    // near = 3 drops A (depth 2) itself: the ray passes it and meets nothing in front.
    scene.camera.farClip = 1000.0f;
    scene.camera.nearClip = 3.0f;
    image = trace(scene, config);
    EXPECT_EQ(at(image, aov::kObjectId, 16, 16), 0.0f);
    EXPECT_EQ(at(image, aov::kMirror, 16, 16), 0.0f);
    saveIfFailed(image);
}

/// demo.json's layout in code: a grid receiver, a mirror behind a box, a point light.
Scene makeDemoScene(int width, int height) {
    Scene scene = makeScene(width, height);
    scene.lights.push_back(
        {LightType::Point, {2.5f, 6.0f, -3.0f}, {0, -1, 0}, {0.9f, 0.9f, 0.85f}});
    scene.shadow = scenes::ShadowSettings{0, 0.5f};
    Object& ground = addObject(scene, "ground", scenes::makeGrid({10, 10}, {10, 10}),
                               addMaterial(scene, {0.3f, 0.6f, 0.2f}), {});
    ground.receiver = true;
    ground.castsShadow = false;
    Object& mirror = addObject(scene, "mirror", scenes::makeQuad({4, 3}), 0,
                               {glm::vec3(1.0f), {0, 180, 0}, {0, 1.5f, 3}});
    mirror.mirror = true;
    mirror.reflectance = 0.9f;
    mirror.castsShadow = false;
    addObject(scene, "crate", scenes::makeBox(glm::vec3(1.0f)),
              addMaterial(scene, {0.7f, 0.4f, 0.2f}),
              {glm::vec3(1.0f), {0, 30, 0}, {0, 0.5f, 0.5f}});
    finish(scene);
    return scene;
}

TEST(RayTracer, SameBytesForOneAndTwoThreads) {
    const Scene scene = makeDemoScene(53, 41);  // partial tiles on both edges
    TraceConfig config;
    config.spp = 3;
    config.layers = true;
    config.virtualImages = true;
    config.threads = 1;
    const Image one = trace(scene, config);
    config.threads = 2;
    const Image two = trace(scene, config);
    ASSERT_EQ(one.channelNames(), two.channelNames());
    for (std::size_t c = 0; c < one.channelNames().size(); ++c) {
        const auto a = one.channel(c);
        const auto b = two.channel(c);
        EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size_bytes()), 0) << one.channelNames()[c];
    }
}

TEST(RayTracer, VirtualImageEqualsTheOneLevelReflectionInsideTheMirror) {
    Scene scene = makeDemoScene(64, 48);
    scene.objects[1].reflectance = 1.0f;
    TraceConfig config;
    config.maxDepth = 1;
    config.virtualImages = true;
    const Image image = trace(scene, config);
    const std::string r = aov::virtualChannel(2, 'R');
    ASSERT_TRUE(image.hasChannel(r));
    ASSERT_TRUE(image.hasChannel(aov::virtualChannel(2, 'B')));
    int inside = 0, outsideDiffers = 0;
    for (int y = 1; y < 47; ++y)
        for (int x = 1; x < 63; ++x) {
            if (at(image, aov::kMirror, x, y) == 1.0f) {
                // Away from the mirror's, the objects' and the shadows' edges.
                if (!testing::isInterior(image, x, y, {aov::kMirror, aov::kObjectId, aov::kShadow}))
                    continue;
                ++inside;
                EXPECT_NEAR(at(image, r.c_str(), x, y), image.at(0, x, y), 1e-4f) << x << "," << y;
            } else if (std::abs(at(image, r.c_str(), x, y) - image.at(0, x, y)) > 1e-3f) {
                ++outsideDiffers;
            }
        }
    EXPECT_GT(inside, 100);
    EXPECT_GT(outsideDiffers, 100);  // outside the mirror it is a different picture
    saveIfFailed(image);
}

TEST(RayTracer, MetadataNamesTheRendererAndItsSettings) {
    TraceConfig config;
    config.spp = 2;
    config.maxDepth = 3;
    config.layers = true;
    const Image image = trace(makeLayerScene(1), config);
    const auto& m = image.metadata();
    EXPECT_EQ(m.at(aov::kMetaRenderer), "raytrace");
    EXPECT_EQ(m.at(aov::kMetaSpp), "2");
    EXPECT_EQ(m.at(aov::kMetaMaxDepth), "3");
    EXPECT_EQ(m.at(aov::kMetaLayers), "on");
    EXPECT_EQ(m.at(aov::kMetaShadowAlpha), "0.5");
    EXPECT_EQ(m.at(aov::kMetaEmbreeVersion), embreeVersion());
    EXPECT_EQ(m.at(aov::kMetaOffsets), aov::formatOffsets(scenes::sampleOffsets(2)));
    EXPECT_FALSE(m.at(aov::kMetaCpuIsa).empty());
    EXPECT_FALSE(m.at(aov::kMetaToolVersion).empty());
}

TEST(RayTracer, BareLoopTracesTheSameRaysAsTheRenderer) {
    const Scene scene = makeDemoScene(40, 30);
    const Tracer tracer(scene, 1);
    for (bool layers : {false, true}) {
        TraceConfig config;
        config.layers = layers;
        TraceStats stats;
        tracer.render(config, &stats);
        const TraceStats bare = traceBare(tracer, config).stats;
        EXPECT_EQ(bare.rays.primary, stats.rays.primary);
        EXPECT_EQ(bare.rays.shadow, stats.rays.shadow);
        EXPECT_EQ(bare.rays.reflection, stats.rays.reflection);
        EXPECT_EQ(stats.rays.primary, 40u * 30u);
        EXPECT_GT(stats.rays.shadow, 0u);
        EXPECT_GT(stats.rays.reflection, 0u);
    }
}

TEST(RayTracer, TimedRenderTracesTheRenderersRaysAndSharesOutItsSecondsByKind) {
    const Scene scene = makeDemoScene(40, 30);
    const Tracer tracer(scene, 1);
    TraceStats stats;
    tracer.render({}, &stats);
    const TimedRun timed = renderTimed(tracer, {});
    EXPECT_EQ(timed.stats.rays.total(), stats.rays.total());
    EXPECT_GT(timed.phases.primary, 0.0);
    EXPECT_GT(timed.phases.shadow, 0.0);
    EXPECT_GT(timed.phases.reflection, 0.0);
    EXPECT_EQ(timed.phases.virtualRays, 0.0);
    const double sum = timed.phases.primary + timed.phases.shadow + timed.phases.reflection +
                       timed.phases.virtualRays;
    EXPECT_NEAR(sum, timed.stats.renderSeconds, 1e-6 * timed.stats.renderSeconds);
    EXPECT_EQ(buildSeconds(tracer), stats.buildSeconds);
    EXPECT_GT(embreeBytes(tracer), 0u);
    EXPECT_GE(embreePeakBytes(tracer), embreeBytes(tracer));
}

TEST(RayTracer, RefusesAnInvalidSceneWhenTheTracerIsMade) {
    // The tile loop trusts one normal per vertex and valid indices: the Tracer checks once.
    Scene scene = makeDemoScene(8, 8);
    scene.objects[0].mesh.normals.pop_back();
    EXPECT_THROW(Tracer(scene, 1), stencilref::Error);
    scene = makeDemoScene(8, 8);
    scene.objects[0].material = int(scene.materials.size());
    EXPECT_THROW(Tracer(scene, 1), stencilref::Error);
    scene = makeDemoScene(8, 8);
    scene.shadow->light = int(scene.lights.size());
    EXPECT_THROW(Tracer(scene, 1), stencilref::Error);
}

TEST(RayTracer, RejectsConfigsOutOfRange) {
    const Scene scene = makeLayerScene(1);
    TraceConfig config;
    config.spp = 0;
    EXPECT_THROW(trace(scene, config), stencilref::Error);
    config.spp = 1;
    config.maxDepth = 65;
    EXPECT_THROW(trace(scene, config), stencilref::Error);
    config.maxDepth = 4;
    config.threads = -1;
    EXPECT_THROW(trace(scene, config), stencilref::Error);
}

}  // namespace
}  // namespace stencilref::raytrace
