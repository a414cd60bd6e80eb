// The stencil rasterizer: each protection shows its artifact only when toggled off, shadows and
// mirrors come out as docs/architecture.md's contract says, llvmpipe and softpipe agree. Scenes are
// built in code and kept small (the suite also runs under ASan + UBSan).

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/aov.h"
#include "core/deadline.h"
#include "core/error.h"
#include "core/image.h"
#include "raster/raster.h"
#include "scenes/matrices.h"
#include "scenes/meshes.h"
#include "scenes/scenes.h"
#include "tests/support/scene_builder.h"

namespace stencilref::raster {
namespace {

using scenes::Mesh;
using scenes::Object;
using scenes::Scene;
using scenes::Transform;
using testing::addMaterial;
using testing::addObject;
using testing::saveIfFailed;

/// Writes the two images a failing test compared (suffixes _a and _b).
void saveImagesIfFailed(const Image& a, const Image& b) {
    saveIfFailed(a, "_a");
    saveIfFailed(b, "_b");
}

const std::filesystem::path kOutputDir =
    std::filesystem::path(STENCILREF_TEST_OUTPUT_DIR) / "raster";

/// A scene with a camera of w x h pixels, one point light that casts shadows at alpha 0.5 and a
/// few untextured materials: 0 default grey, 1 green ground, 2 brown crate, 3 glass.
Scene makeBaseScene(int w, int h) {
    Scene scene;
    scene.path = "test-scene";
    scene.camera.width = w;
    scene.camera.height = h;
    scene.lights.push_back(
        {scenes::LightType::Point, {2.5f, 6.0f, -3.0f}, {0.0f, -1.0f, 0.0f}, {0.9f, 0.9f, 0.85f}});
    scene.shadow = scenes::ShadowSettings{0, 0.5f};
    scene.materials.push_back(scenes::defaultMaterial());
    for (glm::vec3 albedo : {glm::vec3(0.3f, 0.65f, 0.25f), glm::vec3(0.7f, 0.45f, 0.2f),
                             glm::vec3(0.6f, 0.65f, 0.7f)})
        addMaterial(scene, albedo);
    return scene;
}

void finish(Scene& scene) {
    for (Object& o : scene.objects) {
        if (o.mirror || o.receiver) o.castsShadow = false;
        scenes::finishObject(o, "test-scene", "/objects");
    }
    scenes::validateScene(scene, "test-scene");
}

Object& addGround(Scene& scene, glm::vec2 size = {10.0f, 10.0f}) {
    Object& g = addObject(scene, "ground", scenes::makeGrid(size, {4, 4}), 1);
    g.receiver = true;
    return g;
}

Object& addMirror(Scene& scene, glm::vec2 size, const Transform& t, float reflectance) {
    Object& m = addObject(scene, "mirror", scenes::makeQuad(size), 3, t);
    m.mirror = true;
    m.reflectance = reflectance;
    return m;
}

/// The lecture's StencilMirror demo: a crate on a grass receiver, a mirror quad behind it
/// facing the camera.
Scene makeLectureDemo(int w = 128, int h = 96) {
    Scene scene = makeBaseScene(w, h);
    addGround(scene);
    addMirror(scene, {4.0f, 3.0f}, Transform{glm::vec3(1.0f), {0, 180, 0}, {0, 1.5f, 3}}, 0.9f);
    addObject(scene, "crate", scenes::makeBox({1, 1, 1}), 2,
              Transform{glm::vec3(1.0f), {0, 30, 0}, {0, 0.5f, 0.5f}});
    finish(scene);
    return scene;
}

RasterConfig configFor(const Protections& protections) {
    RasterConfig c;
    c.protections = protections;
    return c;
}

RasterConfig configWithout(bool Protections::*protection) {
    RasterConfig c;
    c.protections.*protection = false;
    return c;
}

int countPixels(const Image& image, const std::function<bool(int, int)>& predicate) {
    int n = 0;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x)
            if (predicate(x, y)) ++n;
    return n;
}

float value(const Image& image, const char* channel, int x, int y) {
    return image.at(*image.findChannel(channel), x, y);
}

bool isBackgroundColour(const Image& image, const Scene& scene, int x, int y) {
    for (int k = 0; k < 3; ++k)
        if (std::abs(image.at(std::size_t(k), x, y) - scene.background[k]) > 1e-5f) return false;
    return true;
}

// --- the lecture's demo ------------------------------------------------------------------------

TEST(LectureDemo, StencilDrawsReflectionAndShadowWhereTheyBelong) {
    const Scene scene = makeLectureDemo();
    const Image image = rasterize(scene, RasterConfig{});
    ASSERT_EQ(image.width(), 128);
    for (const char* c : {aov::kMirror, aov::kBounces, aov::kObjectId, aov::kReceiver, aov::kShadow,
                          aov::kShadowLayers, aov::kZ, aov::kStencil})
        EXPECT_TRUE(image.hasChannel(c)) << c;
    // Row 0 is the top: sky there, ground at the bottom.
    EXPECT_EQ(value(image, aov::kObjectId, 64, 0), 0.0f);
    EXPECT_TRUE(std::isinf(value(image, aov::kZ, 64, 0)));
    EXPECT_EQ(value(image, aov::kObjectId, 64, 95), 1.0f);
    const int mirrorPixels =
        countPixels(image, [&](int x, int y) { return value(image, aov::kMirror, x, y) == 1.0f; });
    const int reflectedCrate = countPixels(image, [&](int x, int y) {
        return value(image, aov::kMirror, x, y) == 1.0f &&
               value(image, aov::kObjectId, x, y) == 3.0f &&
               value(image, aov::kBounces, x, y) == 1.0f;
    });
    const int shadowed =
        countPixels(image, [&](int x, int y) { return value(image, aov::kShadow, x, y) == 1.0f; });
    EXPECT_GT(mirrorPixels, 500);
    EXPECT_GT(reflectedCrate, 20);
    EXPECT_GT(shadowed, 5);
    // Every mirror pixel shows the reflection (bounces 1); nothing outside does.
    EXPECT_EQ(countPixels(image,
                          [&](int x, int y) {
                              return (value(image, aov::kMirror, x, y) == 1.0f) !=
                                     (value(image, aov::kBounces, x, y) == 1.0f);
                          }),
              0);
    const auto& m = image.metadata();
    EXPECT_EQ(m.at(aov::kMetaRenderer), "raster");
    EXPECT_EQ(m.at(aov::kMetaVariant), "stencil");
    EXPECT_EQ(m.at(aov::kMetaToggles), "");
    EXPECT_EQ(m.at(aov::kMetaSpp), "1");
    EXPECT_EQ(m.at(aov::kMetaMaxDepth), "1");
    EXPECT_EQ(m.at(aov::kMetaShadowAlpha), "0.5");
    EXPECT_FALSE(m.at(aov::kMetaGlRenderer).empty());
    EXPECT_FALSE(m.at(aov::kMetaMesaVersion).empty());
    saveIfFailed(image);
}

TEST(MirrorStencil, NaiveVariantPaintsReflectedPixelsOutsideTheMirror) {
    const Scene scene = makeLectureDemo();
    const Image stencil = rasterize(scene, configFor(Protections{}));
    const Image naive = rasterize(scene, configFor(Protections::naive()));
    auto leaked = [](const Image& image) {
        return countPixels(image, [&](int x, int y) {
            return value(image, aov::kMirror, x, y) == 0.0f &&
                   value(image, aov::kBounces, x, y) > 0.0f;
        });
    };
    EXPECT_EQ(leaked(stencil), 0);
    EXPECT_GT(leaked(naive), 50);
    EXPECT_EQ(naive.metadata().at(aov::kMetaVariant), "naive");
    EXPECT_EQ(naive.metadata().at(aov::kMetaToggles),
              "no-mirror-stencil,no-shadow-stencil,no-receiver-stencil");
    // The toggle alone leaks the same way, and names the variant.
    const Image toggled = rasterize(scene, configWithout(&Protections::mirrorStencil));
    EXPECT_GT(leaked(toggled), 50);
    EXPECT_EQ(toggled.metadata().at(aov::kMetaVariant), "no-mirror-stencil");
    EXPECT_EQ(toggled.metadata().at(aov::kMetaToggles), "no-mirror-stencil");
    saveImagesIfFailed(stencil, naive);
}

// --- mirrors ------------------------------------------------------------------------------------

/// A mirror facing the camera, a box in front of it, optionally a box behind it.
Scene makeMirrorScene(bool boxBehind, float reflectance = 1.0f) {
    Scene scene = makeBaseScene(96, 72);
    // Seen at an angle, so that the reflected box is not hidden behind the real one.
    scene.camera.eye = {-3.0f, 1.8f, -3.0f};
    scene.camera.target = {0.0f, 1.2f, 3.0f};
    scene.shadow.reset();
    addMirror(scene, {6.0f, 4.0f}, Transform{glm::vec3(1.0f), {0, 180, 0}, {0, 1.5f, 3}},
              reflectance);
    addObject(scene, "box", scenes::makeBox({1.0f, 1.0f, 1.0f}), 2,
              Transform{glm::vec3(1.0f), {20, 35, 0}, {0.8f, 1.2f, 1.0f}});
    if (boxBehind)
        addObject(scene, "behind", scenes::makeBox({1.5f, 1.5f, 1.5f}), 1,
                  Transform{glm::vec3(1.0f), {0, 0, 0}, {-0.8f, 1.5f, 4.5f}});
    finish(scene);
    return scene;
}

/// The scene as seen in the mirror, built directly: every object but the mirror reflected about
/// its plane (transformMesh flips the winding), the lights reflected too, no mirror. An
/// independent oracle for what the reflected pass must draw inside the mirror.
Scene makeMirroredScene(const Scene& scene) {
    Scene virt = scene;
    virt.objects.clear();
    glm::vec4 plane{0.0f};
    for (const Object& o : scene.objects)
        if (o.mirror) plane = o.plane;
    const glm::mat4 r = scenes::reflect(plane);
    for (const Object& o : scene.objects) {
        if (o.mirror) continue;
        Object v = o;
        v.mesh = scenes::transformMesh(o.mesh, r);
        virt.objects.push_back(v);
    }
    for (scenes::Light& l : virt.lights) {
        l.position = glm::vec3(r * glm::vec4(l.position, 1.0f));
        l.direction = glm::vec3(r * glm::vec4(l.direction, 0.0f));
    }
    for (Object& o : virt.objects) scenes::finishObject(o, "mirrored", "/objects");
    return virt;
}

TEST(Mirror, ReflectionMatchesTheMirroredSceneDrawnDirectly) {
    const Scene scene = makeMirrorScene(false);
    const Image image = rasterize(scene, RasterConfig{});
    const Image oracle = rasterize(makeMirroredScene(scene), RasterConfig{});
    int compared = 0, off = 0;
    for (int y = 1; y + 1 < image.height(); ++y)
        for (int x = 1; x + 1 < image.width(); ++x) {
            if (value(image, aov::kMirror, x, y) != 1.0f) continue;
            // objectIds differ by the mirror's index: compare colour away from silhouettes.
            ++compared;
            for (int k = 0; k < 3; ++k)
                if (std::abs(image.at(std::size_t(k), x, y) - oracle.at(std::size_t(k), x, y)) >
                    2e-3f) {
                    ++off;
                    break;
                }
            if (value(image, aov::kObjectId, x, y) == 2.0f &&
                value(oracle, aov::kObjectId, x, y) == 1.0f) {
                EXPECT_NEAR(value(image, aov::kZ, x, y), value(oracle, aov::kZ, x, y), 1e-3f);
            }
        }
    EXPECT_GT(compared, 2000);
    EXPECT_LE(off, compared / 100) << off << " of " << compared << " mirror pixels differ";
    saveImagesIfFailed(image, oracle);
}

TEST(CullFlip, WithoutItTheReflectedBoxIsDrawnInsideOut) {
    const Scene scene = makeMirrorScene(false);
    const Image good = rasterize(scene, RasterConfig{});
    const Image bad = rasterize(scene, configWithout(&Protections::cullFlip));
    // Inside out: the box's far faces are drawn, so its reflected depth grows.
    double sumGood = 0.0, sumBad = 0.0;
    int both = 0;
    for (int y = 0; y < good.height(); ++y)
        for (int x = 0; x < good.width(); ++x)
            if (value(good, aov::kMirror, x, y) == 1.0f &&
                value(good, aov::kObjectId, x, y) == 2.0f &&
                value(bad, aov::kObjectId, x, y) == 2.0f) {
                sumGood += value(good, aov::kZ, x, y);
                sumBad += value(bad, aov::kZ, x, y);
                ++both;
            }
    ASSERT_GT(both, 50);
    EXPECT_GT((sumBad - sumGood) / both, 0.3);
    saveImagesIfFailed(good, bad);
}

TEST(ClipPlane, WithoutItWhatIsBehindTheMirrorAppearsInIt) {
    const Scene scene = makeMirrorScene(true);
    const Image good = rasterize(scene, RasterConfig{});
    const Image bad = rasterize(scene, configWithout(&Protections::clipPlane));
    auto behindInMirror = [](const Image& image) {
        return countPixels(image, [&](int x, int y) {
            return value(image, aov::kMirror, x, y) == 1.0f &&
                   value(image, aov::kObjectId, x, y) == 3.0f;
        });
    };
    EXPECT_EQ(behindInMirror(good), 0);
    EXPECT_GT(behindInMirror(bad), 50);
    saveImagesIfFailed(good, bad);
}

TEST(DepthReset, WithoutItTheReflectionIsHiddenBehindTheMirror) {
    const Scene scene = makeMirrorScene(false, 0.8f);
    const Image good = rasterize(scene, RasterConfig{});
    const Image bad = rasterize(scene, configWithout(&Protections::depthReset));
    auto reflected = [](const Image& image) {
        return countPixels(image, [&](int x, int y) {
            return value(image, aov::kMirror, x, y) == 1.0f &&
                   value(image, aov::kBounces, x, y) == 1.0f;
        });
    };
    const int mirror =
        countPixels(good, [&](int x, int y) { return value(good, aov::kMirror, x, y) == 1.0f; });
    EXPECT_GT(mirror, 2000);
    EXPECT_EQ(reflected(good), mirror);
    EXPECT_EQ(reflected(bad), 0);
    saveImagesIfFailed(good, bad);
}

TEST(Mirror, ReflectingOnlyBackgroundShowsBackgroundBlendedWithItsSurface) {
    Scene scene = makeBaseScene(64, 48);
    scene.camera.eye = {0.0f, 0.0f, -3.0f};
    scene.camera.target = {0.0f, 0.0f, 0.0f};
    scene.lights[0] = {scenes::LightType::Directional,
                       glm::vec3(0.0f),
                       glm::normalize(glm::vec3(0.3f, -0.5f, 1.0f)),
                       {0.9f, 0.9f, 0.85f}};
    scene.shadow.reset();
    const float r = 0.75f;
    addMirror(scene, {8.0f, 8.0f}, Transform{glm::vec3(1.0f), {0, 180, 0}, {0, 0, 0}}, r);
    finish(scene);
    const Image image = rasterize(scene, RasterConfig{});
    const scenes::Object& mirror = scene.objects[0];
    const glm::vec3 n = glm::vec3(mirror.plane);
    const float ndotl = std::max(0.0f, glm::dot(n, -scene.lights[0].direction));
    const glm::vec3 surface =
        scene.materials[3].albedo * (scene.ambient + scene.lights[0].color * ndotl);
    const glm::vec3 expected = r * scene.background + (1.0f - r) * surface;
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            ASSERT_EQ(value(image, aov::kMirror, x, y), 1.0f) << x << "," << y;
            ASSERT_EQ(value(image, aov::kBounces, x, y), 1.0f);
            ASSERT_EQ(value(image, aov::kObjectId, x, y), 0.0f);
            ASSERT_TRUE(std::isinf(value(image, aov::kZ, x, y)));
            for (int k = 0; k < 3; ++k)
                ASSERT_NEAR(image.at(std::size_t(k), x, y), expected[k], 1e-4f);
        }
}

TEST(Mirror, SeenFromBehindReflectsNothing) {
    Scene scene = makeMirrorScene(false);
    // Turn the mirror around: its front faces away from the eye.
    scene.objects[0].mesh =
        scenes::transformMesh(scenes::makeQuad({6.0f, 4.0f}),
                              Transform{glm::vec3(1.0f), {0, 0, 0}, {0, 1.5f, 3}}.matrix());
    scenes::finishObject(scene.objects[0], "test-scene", "/objects/0");
    const Image image = rasterize(scene, RasterConfig{});
    EXPECT_EQ(countPixels(image,
                          [&](int x, int y) {
                              return value(image, aov::kMirror, x, y) != 0.0f ||
                                     value(image, aov::kBounces, x, y) != 0.0f;
                          }),
              0);
}

// --- shadows ------------------------------------------------------------------------------------

/// A receiver ground and one caster above it, seen from above.
Scene makeShadowScene(Mesh caster, const Transform& t, glm::vec2 groundSize = {10.0f, 10.0f}) {
    Scene scene = makeBaseScene(96, 72);
    scene.camera.eye = {0.0f, 5.0f, -4.0f};
    scene.camera.target = {0.0f, 0.0f, 0.5f};
    scene.lights[0].position = {2.0f, 5.0f, 2.5f};  // shadows fall towards the camera
    addGround(scene, groundSize);
    addObject(scene, "caster", caster, 2, t);
    finish(scene);
    return scene;
}

void expectDoubleBlending(const Scene& scene, const std::string& name, float minMaxLayers,
                          int closedPercent) {
    SCOPED_TRACE(name);
    Scene lit = scene;
    lit.shadow->alpha = 0.0f;
    const float alpha = scene.shadow->alpha;
    const Image reference = rasterize(lit, RasterConfig{});
    const Image once = rasterize(scene, RasterConfig{});
    const Image twice = rasterize(scene, configWithout(&Protections::shadowStencil));
    int shadowed = 0, layered = 0;
    float maxLayers = 0.0f;
    for (int y = 0; y < once.height(); ++y)
        for (int x = 0; x < once.width(); ++x) {
            if (value(once, aov::kShadow, x, y) != 1.0f) continue;
            const float layers = value(once, aov::kShadowLayers, x, y);
            EXPECT_EQ(layers, value(twice, aov::kShadowLayers, x, y));
            ++shadowed;
            if (layers >= 2.0f) ++layered;
            maxLayers = std::max(maxLayers, layers);
            for (int k = 0; k < 3; ++k) {
                const float lit0 = reference.at(std::size_t(k), x, y);
                ASSERT_NEAR(once.at(std::size_t(k), x, y), (1.0f - alpha) * lit0, 1e-4f)
                    << x << "," << y;
                ASSERT_NEAR(twice.at(std::size_t(k), x, y), std::pow(1.0f - alpha, layers) * lit0,
                            1e-4f)
                    << x << "," << y << " layers " << layers;
            }
        }
    EXPECT_GT(shadowed, 100);
    // A closed caster: every shadowed pixel is covered at least twice (front and back), but for
    // pixels on the silhouette (and, for the teapot, its open spout and lid seam).
    EXPECT_GE(layered, shadowed * closedPercent / 100);
    EXPECT_GE(maxLayers, minMaxLayers);
    saveImagesIfFailed(once, twice);
}

TEST(ShadowStencil, AClosedCasterDoubleBlendsOnlyWithoutTheAcceptOnceBit) {
    expectDoubleBlending(makeShadowScene(scenes::makeBox({1, 1, 1}),
                                         Transform{glm::vec3(1.0f), {0, 30, 0}, {0, 1.0f, 0.5f}}),
                         "double_blend_box", 2.0f, 95);
}

TEST(ShadowStencil, TheTeapotOverlapsItselfMore) {
    expectDoubleBlending(makeShadowScene(scenes::makeTeapot(3),
                                         Transform{glm::vec3(0.4f), {0, 30, 0}, {0, 0.3f, 0.5f}}),
                         "double_blend_teapot", 3.0f, 90);
}

TEST(ReceiverStencil, WithoutItTheShadowHangsOffTheReceiversEdge) {
    // A small receiver; the box's shadow falls partly beyond its edge, onto the background.
    const Scene scene =
        makeShadowScene(scenes::makeBox({1, 1, 1}),
                        Transform{glm::vec3(1.0f), {0, 0, 0}, {-0.6f, 1.2f, 0.5f}}, {2.0f, 2.0f});
    const Image good = rasterize(scene, RasterConfig{});
    const Image bad = rasterize(scene, configWithout(&Protections::receiverStencil));
    auto overhang = [&](const Image& image) {
        return countPixels(image, [&](int x, int y) {
            return value(image, aov::kObjectId, x, y) == 0.0f &&
                   !isBackgroundColour(image, scene, x, y);
        });
    };
    EXPECT_EQ(overhang(good), 0);
    EXPECT_GT(overhang(bad), 20);
    saveImagesIfFailed(good, bad);
}

TEST(CasterClip, WithoutItCasterPartsBelowTheReceiverCastFalseShadows) {
    // The box lies entirely below the ground plane: nothing of it can shadow the ground.
    const Scene scene = makeShadowScene(
        scenes::makeBox({1, 1, 1}), Transform{glm::vec3(1.0f), {0, 20, 0}, {-0.5f, -1.0f, 0.5f}});
    const Image good = rasterize(scene, RasterConfig{});
    const Image bad = rasterize(scene, configWithout(&Protections::casterClip));
    auto shadowed = [](const Image& image) {
        return countPixels(image,
                           [&](int x, int y) { return value(image, aov::kShadow, x, y) > 0.0f; });
    };
    EXPECT_EQ(shadowed(good), 0);
    EXPECT_GT(shadowed(bad), 20);
    saveImagesIfFailed(good, bad);
}

TEST(Shadow, ShowsInsideTheReflectionToo) {
    const Scene scene = makeLectureDemo();
    const Image image = rasterize(scene, RasterConfig{});
    const int reflectedShadow = countPixels(image, [&](int x, int y) {
        return value(image, aov::kMirror, x, y) == 1.0f &&
               value(image, aov::kShadow, x, y) == 1.0f &&
               value(image, aov::kReceiver, x, y) == 1.0f;
    });
    EXPECT_GT(reflectedShadow, 3);
}

// --- sampling -----------------------------------------------------------------------------------

TEST(Sampling, PixelXYSamplesTheImagePointAtItsOffset) {
    // A quad facing the camera covers the image left of x = X0 + e and above y = Y0 + e, with e
    // between the second sample's offset and the centre: only the second sample covers pixel
    // (X0, Y0), so it is half quad, half background (a jitter the wrong way gives background).
    const std::vector<glm::vec2> offsets = scenes::sampleOffsets(2);
    ASSERT_EQ(offsets.size(), 2u);
    ASSERT_LT(offsets[1].x, 0.5f);
    ASSERT_LT(offsets[1].y, 0.5f);
    Scene scene = makeBaseScene(32, 24);
    scene.camera.eye = {0.0f, 0.0f, -5.0f};
    scene.camera.target = {0.0f, 0.0f, 0.0f};
    scene.shadow.reset();
    // A directional light: the quad's colour is the same at every point.
    scene.lights[0] = {
        scenes::LightType::Directional, glm::vec3(0.0f), {0.0f, 0.0f, 1.0f}, {0.9f, 0.9f, 0.85f}};
    const int x0 = 20, y0 = 9;
    const float ex = 0.5f * (offsets[1].x + 0.5f), ey = 0.5f * (offsets[1].y + 0.5f);
    // Where the rays through the edge points meet the plane z = 0.
    auto onPlane = [&](float px, float py) {
        const glm::vec3 d = scene.camera.rayDirection(px, py);
        return scene.camera.eye + d * (-scene.camera.eye.z / d.z);
    };
    const glm::vec3 corner = onPlane(float(x0) + ex, float(y0) + ey);
    // Image right is world -x here (camera looks down +z), image down is world -y.
    const float left = 20.0f, top = 20.0f;
    Object& q = addObject(scene, "quad", scenes::makeQuad({left - corner.x, top - corner.y}), 2,
                          Transform{glm::vec3(1.0f),
                                    {0, 180, 0},
                                    {0.5f * (left + corner.x), 0.5f * (top + corner.y), 0.0f}});
    (void)q;
    finish(scene);
    RasterConfig config;
    config.spp = 2;
    const Image image = rasterize(scene, config);
    const Image centre = rasterize(scene, RasterConfig{});
    const float quadRed = centre.at(0, x0 - 2, y0 - 2);
    EXPECT_NE(quadRed, scene.background.r);
    EXPECT_NEAR(centre.at(0, x0, y0), scene.background.r, 1e-6f);
    EXPECT_NEAR(image.at(0, x0, y0), 0.5f * (quadRed + scene.background.r), 1e-3f);
    EXPECT_NEAR(image.at(0, x0 + 1, y0), scene.background.r, 1e-6f);
    EXPECT_NEAR(image.at(0, x0, y0 + 1), scene.background.r, 1e-6f);
    // AOVs come from the centre sample.
    EXPECT_EQ(value(image, aov::kObjectId, x0, y0), 0.0f);
    EXPECT_EQ(image.metadata().at(aov::kMetaSpp), "2");
}

// --- drivers and errors -------------------------------------------------------------------------

constexpr const char* kChildOutput = "STENCILREF_RASTER_CHILD_OUTPUT";

/// Runs this test binary's DISABLED_Child test with `environment` prefixed; returns its status.
int runChild(const std::string& environment, const std::filesystem::path& output) {
    const std::string command = fmt::format(
        "{} {}={} /proc/{}/exe --gtest_also_run_disabled_tests "
        "--gtest_filter=RasterChild.DISABLED_RenderLectureDemo > {}.log 2>&1",
        environment, kChildOutput, output.string(), ::getpid(), output.string());
    return std::system(command.c_str());
}

TEST(RasterChild, DISABLED_RenderLectureDemo) {
    const char* out = std::getenv(kChildOutput);
    ASSERT_NE(out, nullptr);
    try {
        Scene scene = makeLectureDemo(128, 96);
        // A texture too, so that both drivers' samplers are compared.
        auto texture = std::make_shared<scenes::Texture>();
        texture->width = texture->height = 8;
        for (int t = 0; t < 8; ++t)
            for (int s = 0; s < 8; ++s)
                texture->texels.push_back((s + t) % 2 ? glm::vec3(0.9f, 0.8f, 0.6f)
                                                      : glm::vec3(0.3f, 0.2f, 0.1f));
        scene.materials[2].texture = texture;
        writeImage(rasterize(scene, RasterConfig{}), out);
    } catch (const Error& e) {
        std::ofstream(std::string(out) + ".err") << e.what();
        FAIL() << e.what();
    }
}

TEST(Drivers, LlvmpipeAndSoftpipeAgreeWithinOneLevelOfSrgb) {
    std::filesystem::create_directories(kOutputDir);
    const auto llvm = kOutputDir / "driver_llvmpipe.exr";
    const auto soft = kOutputDir / "driver_softpipe.exr";
    ASSERT_EQ(runChild("GALLIUM_DRIVER=llvmpipe", llvm), 0);
    ASSERT_EQ(runChild("GALLIUM_DRIVER=softpipe", soft), 0);
    const Image a = readImage(llvm);
    const Image b = readImage(soft);
    EXPECT_NE(a.metadata().at(aov::kMetaGlRenderer).find("llvmpipe"), std::string::npos);
    EXPECT_NE(b.metadata().at(aov::kMetaGlRenderer).find("softpipe"), std::string::npos);
    ASSERT_EQ(a.width(), b.width());
    int off = 0;
    for (int y = 0; y < a.height(); ++y)
        for (int x = 0; x < a.width(); ++x)
            for (int k = 0; k < 3; ++k) {
                const float da = linearToSrgb(std::clamp(a.at(std::size_t(k), x, y), 0.0f, 1.0f));
                const float db = linearToSrgb(std::clamp(b.at(std::size_t(k), x, y), 0.0f, 1.0f));
                if (std::abs(da - db) > 1.0f / 255.0f + 1e-6f) {
                    ++off;
                    break;
                }
            }
    // "A handful": rasterization rules agree, so only a few edge pixels may differ.
    EXPECT_LE(off, int(a.pixelCount() / 200)) << off << " pixels differ by more than 1/255";
    saveImagesIfFailed(a, b);
}

TEST(Errors, AnUnknownGalliumDriverIsAClearErrorNotACrash) {
    std::filesystem::create_directories(kOutputDir);
    const auto out = kOutputDir / "driver_bogus.exr";
    std::filesystem::remove(std::filesystem::path(out.string() + ".err"));
    EXPECT_NE(runChild("GALLIUM_DRIVER=nosuchdriver", out), 0);
    std::ifstream err(out.string() + ".err");
    std::stringstream text;
    text << err.rdbuf();
    EXPECT_NE(text.str().find("GALLIUM_DRIVER=nosuchdriver"), std::string::npos) << text.str();
}

TEST(Errors, TooManyMirrorsForTheStencilTable) {
    Scene scene = makeBaseScene(16, 16);
    for (int i = 0; i < kMaxMirrors + 1; ++i)
        addMirror(scene, {1.0f, 1.0f},
                  Transform{glm::vec3(1.0f), {0, 180, 0}, {float(i) * 1.5f - 6.0f, 1.0f, 3.0f}},
                  1.0f);
    finish(scene);
    try {
        (void)rasterize(scene, RasterConfig{});
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("at most 7"), std::string::npos) << e.what();
    }
}

TEST(Errors, ASampleCountBelowOneIsRefusedNamingTheSettingNotAFlag) {
    const Scene scene = makeBaseScene(8, 8);
    RasterConfig config;
    config.spp = 0;
    try {
        (void)rasterize(scene, config);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("samples per pixel"), std::string::npos) << what;
        EXPECT_EQ(what.find("--"), std::string::npos) << what;
    }
}

TEST(Errors, ASceneBuiltInCodeIsValidatedWhenTheRasterizerIsMade) {
    Scene badMaterial = makeBaseScene(16, 16);
    addObject(badMaterial, "box", scenes::makeBox({1, 1, 1}), 9);  // 4 materials
    scenes::finishObject(badMaterial.objects[0], "test-scene", "/objects/0");
    EXPECT_THROW(Rasterizer{badMaterial}, Error);

    Scene noNormals = makeBaseScene(16, 16);
    addObject(noNormals, "box", scenes::makeBox({1, 1, 1}), 1).mesh.normals.clear();
    scenes::finishObject(noNormals.objects[0], "test-scene", "/objects/0");
    EXPECT_THROW(Rasterizer{noNormals}, Error);

    Scene badLight = makeBaseScene(16, 16);
    badLight.shadow->light = 1;  // one light
    EXPECT_THROW(Rasterizer{badLight}, Error);
}

// --- the shader's light arrays ------------------------------------------------------------------

/// A quad facing the camera, filling the image, lit head-on by `lights` directional lights of
/// colours 0.01, 0.02, ...: each light adds a different amount, so a lost one shows.
Scene makeManyLightsScene(int lights) {
    Scene scene = makeBaseScene(16, 12);
    scene.camera.eye = {0.0f, 0.0f, -3.0f};
    scene.camera.target = {0.0f, 0.0f, 0.0f};
    scene.shadow.reset();
    scene.lights.clear();
    for (int i = 0; i < lights; ++i)
        scene.lights.push_back({scenes::LightType::Directional,
                                glm::vec3(0.0f),
                                {0.0f, 0.0f, 1.0f},
                                glm::vec3(0.01f * float(i + 1))});
    addObject(scene, "wall", scenes::makeQuad({20.0f, 20.0f}), 2,
              Transform{glm::vec3(1.0f), {0, 180, 0}, {0, 0, 0}});
    finish(scene);
    return scene;
}

TEST(Lights, AllKMaxLightsLightsReachTheShader) {
    ASSERT_EQ(kMaxLights, 16);
    const Scene scene = makeManyLightsScene(kMaxLights);
    const Image image = rasterize(scene, RasterConfig{});
    // n.l = 1 for every light: c = albedo * (ambient + 0.01 * (1 + 2 + ... + 16)).
    const glm::vec3 expected = scene.materials[2].albedo * (scene.ambient + glm::vec3(1.36f));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(image.at(std::size_t(k), 8, 6), expected[k], 1e-4f);
}

TEST(Lights, OneMoreThanKMaxLightsIsRefused) {
    const Scene scene = makeManyLightsScene(kMaxLights + 1);
    try {
        Rasterizer rasterizer(scene);
        FAIL() << "expected an error";
    } catch (const Error& e) {
        EXPECT_EQ(e.location(), "/lights");
        EXPECT_NE(std::string(e.what()).find("17 lights"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("at most 16"), std::string::npos) << e.what();
    }
}

// --- the deadline ------------------------------------------------------------------------------

TEST(Deadline, APassedOneStopsTheRenderAndAFarOneChangesNoPixel) {
    const Scene scene = makeLectureDemo(32, 24);
    Rasterizer rasterizer(scene);
    RasterConfig config;
    const Image plain = rasterizer.render(config);

    config.deadline = Deadline(Deadline::Clock::now() - std::chrono::seconds(1), 2.5);
    try {
        (void)rasterizer.render(config);
        FAIL() << "a render past its deadline finished";
    } catch (const OverTimeError& e) {
        EXPECT_EQ(e.file(), "test-scene");
        EXPECT_EQ(e.message(), "over the time limit of 2.5 s");
    }

    // Stopped between passes, the Rasterizer draws the next frame whole.
    config.deadline = Deadline::after(3600.0);
    const Image timed = rasterizer.render(config);
    ASSERT_EQ(timed.channelNames(), plain.channelNames());
    for (std::size_t c = 0; c < plain.channelNames().size(); ++c)
        EXPECT_TRUE(
            std::equal(plain.channel(c).begin(), plain.channel(c).end(), timed.channel(c).begin()))
            << plain.channelNames()[c];
}

}  // namespace
}  // namespace stencilref::raster
