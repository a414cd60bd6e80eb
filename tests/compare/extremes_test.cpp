// Accepted extremes render alike: for cameras and scales at the edges of what the scene format
// accepts (docs/limits.md), the stencil rasterizer and the one-level ray-traced reference
// (`trace --max-depth 1 --layers --virtual`) agree, compare's verdict passing as it does for the
// bundled scenes. A camera or scale the format accepts but the renderers draw differently would
// make a difference that is not the technique's.
//
// The scene is the demo's layout, untextured (a receiver ground, a mirror behind a crate, a point
// light casting the crate's shadow), scaled as a whole by `scale`; the camera looks at the crate
// from the demo's direction, pulled back so that a field of view frames what the demo's 50
// degrees frame. Images are 64 x 48, so the whole sweep takes seconds.

#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "compare/compare.h"
#include "core/image.h"
#include "raster/raster.h"
#include "raytrace/raytrace.h"
#include "scenes/limits.h"
#include "scenes/scenes.h"
#include "tests/support/scene_builder.h"

namespace stencilref {
namespace {

/// One accepted extreme: the scene's scale and the camera's field of view and clip depths.
struct Extreme {
    std::string name;
    double scale = 1.0;  ///< every length of the demo's layout times this
    double fovYDeg = 50.0;
    double nearClip = 0.05;
    double farClip = 1000.0;
};

/// The demo's layout scaled by e.scale, seen with e's camera, as a scene file's text.
std::string sceneJson(const Extreme& e) {
    const double s = e.scale;
    // The demo's eye (0, 2.5, -6) lies (0, 1.7, -6.5) from its target; here that offset, pulled
    // back by tan(25°) / tan(fov / 2), is taken from the crate's centre (0, 0.5, 0.5).
    const double pi = std::acos(-1.0);
    const double pull = std::tan(25.0 * pi / 180.0) / std::tan(e.fovYDeg * pi / 360.0);
    const double ey = 0.5 + 1.7 * pull, ez = 0.5 - 6.5 * pull;
    return fmt::format(
        R"({{
  "format": 1,
  "camera": {{"eye": [0, {ey:.17g}, {ez:.17g}], "target": [0, {ty:.17g}, {tz:.17g}],
             "fov_y_deg": {fov:.17g}, "near": {near:.17g}, "far": {far:.17g},
             "width": 64, "height": 48}},
  "ambient": [0.25, 0.25, 0.25],
  "lights": [{{"type": "point", "position": [{lx:.17g}, {ly:.17g}, {lz:.17g}],
              "color": [0.9, 0.9, 0.85]}}],
  "shadow": {{"light": 0, "alpha": 0.5}},
  "materials": {{"ground": {{"albedo": [0.3, 0.55, 0.25]}},
                "glass": {{"albedo": [0.6, 0.65, 0.7]}},
                "crate": {{"albedo": [0.7, 0.45, 0.2]}}}},
  "objects": [
    {{"name": "ground", "mesh": {{"type": "grid", "size": [10, 10], "divisions": [10, 10]}},
     "material": "ground", "receiver": true,
     "transform": {{"scale": [{s:.17g}, {s:.17g}, {s:.17g}]}}}},
    {{"name": "mirror", "mesh": {{"type": "quad", "size": [4, 3]}}, "material": "glass",
     "transform": {{"scale": [{s:.17g}, {s:.17g}, {s:.17g}], "rotate_deg": [0, 180, 0],
                   "translate": [0, {my:.17g}, {mz:.17g}]}},
     "mirror": {{"reflectance": 0.9}}}},
    {{"name": "crate", "mesh": {{"type": "box", "size": [1, 1, 1]}}, "material": "crate",
     "transform": {{"scale": [{s:.17g}, {s:.17g}, {s:.17g}], "rotate_deg": [0, 30, 0],
                   "translate": [0, {ty:.17g}, {tz:.17g}]}}}}
  ]
}})",
        fmt::arg("ey", ey * s), fmt::arg("ez", ez * s), fmt::arg("ty", 0.5 * s),
        fmt::arg("tz", 0.5 * s), fmt::arg("fov", e.fovYDeg), fmt::arg("near", e.nearClip),
        fmt::arg("far", e.farClip), fmt::arg("lx", 2.5 * s), fmt::arg("ly", 6.0 * s),
        fmt::arg("lz", -3.0 * s), fmt::arg("s", s), fmt::arg("my", 1.5 * s),
        fmt::arg("mz", 3.0 * s));
}

/// The demo's layout lies within 18 units of the eye along every path (the ground's far
/// corner seen in the mirror), times the scale and the pull-back.
constexpr double kSceneDepth = 20.0;

/// Renders `e` both ways and requires compare's verdict to pass.
void expectAgreement(const Extreme& e) {
    SCOPED_TRACE(e.name);
    const scenes::Scene scene = scenes::parseScene(sceneJson(e), e.name + ".json");
    raytrace::TraceConfig traceConfig;
    traceConfig.maxDepth = 1;
    traceConfig.layers = true;
    traceConfig.virtualImages = true;
    const Image reference = raytrace::trace(scene, traceConfig);
    const Image test = raster::rasterize(scene, raster::RasterConfig{});
    const compare::CompareResult r = compare::compare(reference, test, compare::CompareConfig{});
    EXPECT_EQ(r.exitCode(), 0) << r.reason;
    EXPECT_EQ(r.diagnosis.undiagnosedPixels, 0u);
    testing::saveIfFailed(reference, "_" + e.name + "_reference");
    testing::saveIfFailed(test, "_" + e.name + "_raster");
}

TEST(AcceptedExtremes, TheDemoLayoutAgreesAsABaseline) { expectAgreement({"baseline"}); }

TEST(AcceptedExtremes, FarOverNearUpToTheBoundAgrees) {
    const double r = scenes::kMaxFarNearRatio;
    // The scene near the far plane, where the depth buffer is coarsest: far / near up to r,
    // the scene at view depths of a quarter to nine tenths of far.
    for (double ratio : {1e3, 1e4, r})
        expectAgreement(
            {fmt::format("far_near_{:g}", ratio), 1.0, 50.0, kSceneDepth / ratio, kSceneDepth});
    // The default far with near as small as the bound lets it be.
    expectAgreement({"smallest_near", 1.0, 50.0, 1000.0 / r, 1000.0});
    // The largest far the format takes, near at the bound: the scene scaled by 1e5 so that it
    // lies beyond near (3.3e4).
    expectAgreement({"largest_far", 1e5, 50.0, 1e9 / r, 1e9});
}

TEST(AcceptedExtremes, TinyAndHugeScenesAgree) {
    const double r = scenes::kMaxFarNearRatio;
    // Scale 1e-6 is the smallest a transform takes; near then is at its smallest, 1e-9.
    expectAgreement({"scale_1e-6", 1e-6, 50.0, 1e-9, kSceneDepth * 1e-6});
    expectAgreement({"scale_1e-4", 1e-4, 50.0, kSceneDepth * 1e-4 / r, kSceneDepth * 1e-4});
    // Scale 1e5 makes the ground 1e6 wide and puts the eye 6.5e5 away: at the coordinate limit.
    expectAgreement({"scale_1e5", 1e5, 50.0, kSceneDepth * 1e5 / r, kSceneDepth * 1e5});
}

TEST(AcceptedExtremes, TinyFieldsOfViewAgree) {
    const double pi = std::acos(-1.0);
    // The smallest field of view 48 rows take: a pixel of kMinPixelAngle.
    const double smallest = 360.0 / pi * std::atan(scenes::kMinPixelAngle * 24.0);
    for (double fov : {1.0, 0.1, smallest}) {
        // The pull-back puts the eye 6.7 * tan(25°) / tan(fov / 2) away; near and far hold the
        // scene from half to twice that distance, as a telephoto camera's would.
        const double pull = std::tan(25.0 * pi / 180.0) / std::tan(fov * pi / 360.0);
        const double distance = 6.7 * pull;
        expectAgreement({fmt::format("fov_{:g}", fov), 1.0, fov, distance / 2, distance * 2});
    }
}

}  // namespace
}  // namespace stencilref
