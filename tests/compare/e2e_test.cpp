// End to end on the bundled scenes, through the CLI as a user runs it: the ray-traced one-level
// reference (`trace --layers --virtual --max-depth 1`) against the rasterizer, complete and
// with each of its seven protections turned off. Each protection, missing, must fail with the
// class docs/compare.md gives for it.

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_cli.h"

namespace {

using stencilref::testing::CliRun;
using stencilref::testing::runCli;

const std::string kScenes = std::string(STENCILREF_SOURCE_DIR) + "/scenes/";

std::string scratch(const std::string& name) {
    return stencilref::testing::scratchPath("compare_e2e_test", name).string();
}

/// A scene like the demo, untextured, with a box behind the mirror: only the clip plane keeps
/// it out of the reflection.
std::string behindMirrorScene() {
    const std::string path = scratch("behind_mirror.json");
    std::ofstream(path) << R"({
  "format": 1,
  "camera": {"eye": [0, 2.5, -6], "target": [0, 0.8, 0.5], "fov_y_deg": 50,
             "width": 320, "height": 240},
  "ambient": [0.25, 0.25, 0.25],
  "lights": [{"type": "point", "position": [2.5, 6, -3], "color": [0.9, 0.9, 0.85]}],
  "shadow": {"light": 0, "alpha": 0.5},
  "materials": {"ground": {"albedo": [0.3, 0.55, 0.25]}, "glass": {"albedo": [0.6, 0.65, 0.7]},
                "crate": {"albedo": [0.7, 0.45, 0.2]}, "hidden": {"albedo": [0.9, 0.1, 0.6]}},
  "objects": [
    {"name": "ground", "mesh": {"type": "grid", "size": [10, 10], "divisions": [10, 10]},
     "material": "ground", "receiver": true},
    {"name": "mirror", "mesh": {"type": "quad", "size": [4, 3]}, "material": "glass",
     "transform": {"rotate_deg": [0, 180, 0], "translate": [0, 1.5, 3]},
     "mirror": {"reflectance": 0.9}},
    {"name": "crate", "mesh": {"type": "box", "size": [1, 1, 1]}, "material": "crate",
     "transform": {"rotate_deg": [0, 30, 0], "translate": [0, 0.5, 0.5]}},
    {"name": "behind", "mesh": {"type": "box", "size": [1.2, 1.2, 1.2]}, "material": "hidden",
     "transform": {"translate": [0.8, 0.6, 4.2]}}
  ]
})";
    return path;
}

std::string scenePath(const std::string& scene) {
    return scene == "behind_mirror" ? behindMirrorScene() : kScenes + scene + ".json";
}

/// The one-level reference of `scene`, traced once per test run.
std::string reference(const std::string& scene, int maxDepth = 1) {
    static std::map<std::string, std::string> traced;
    const std::string key = scene + "/" + std::to_string(maxDepth);
    if (const auto it = traced.find(key); it != traced.end()) return it->second;
    const std::string out = scratch(scene + ".depth" + std::to_string(maxDepth) + ".exr");
    const CliRun r = runCli("trace '" + scenePath(scene) + "' -o '" + out +
                            "' --layers --virtual --max-depth " + std::to_string(maxDepth));
    EXPECT_EQ(r.status, 0) << r.out;
    return traced[key] = out;
}

/// The rasterizer's image of `scene` with `flags`, as `extension` (".exr" or ".png").
std::string raster(const std::string& scene, const std::string& flags,
                   const std::string& extension = ".exr") {
    std::string name = scene + flags + extension;
    for (char& c : name)
        if (c == ' ') c = '_';
    const std::string out = scratch(name);
    const CliRun r = runCli("raster '" + scenePath(scene) + "' -o '" + out + "' " + flags);
    EXPECT_EQ(r.status, 0) << r.out;
    return out;
}

struct Verdict {
    int status = -1;
    nlohmann::json json;
};

Verdict compareJson(const std::string& ref, const std::string& test) {
    const CliRun r = runCli("compare '" + ref + "' '" + test + "' --json -");
    Verdict v;
    v.status = r.status;
    try {
        v.json = nlohmann::json::parse(r.out);
    } catch (const std::exception&) {
        ADD_FAILURE() << r.out;
    }
    return v;
}

std::size_t pixels(const nlohmann::json& j, const std::string& cls) {
    for (const auto& c : j["diagnosis"]["classes"])
        if (c["name"] == cls) return c["pixels"].get<std::size_t>();
    ADD_FAILURE() << "no class " << cls;
    return 0;
}

/// The class with the most pixels, edges left out (shifted edges come with every change).
std::string dominantClass(const nlohmann::json& j) {
    std::string best = "none";
    std::size_t most = 0;
    for (const auto& c : j["diagnosis"]["classes"])
        if (c["name"] != "edge" && c["pixels"].get<std::size_t>() > most)
            most = c["pixels"].get<std::size_t>(), best = c["name"].get<std::string>();
    return best;
}

/// Turning `toggle` off on `scene` fails the comparison with `cls` as its main class.
void expectProtection(const std::string& scene, const std::string& toggle, const std::string& cls) {
    SCOPED_TRACE(scene + " --" + toggle);
    const Verdict v = compareJson(reference(scene), raster(scene, "--" + toggle));
    EXPECT_EQ(v.status, 1) << v.json.dump(1);
    EXPECT_EQ(dominantClass(v.json), cls) << v.json["diagnosis"]["classes"].dump();
    EXPECT_GT(pixels(v.json, cls), 50u);
    EXPECT_NE(v.json["verdict"]["reason"].get<std::string>().find(cls), std::string::npos)
        << v.json["verdict"]["reason"];
}

TEST(EndToEnd, TheStencilVariantPassesAgainstTheOneLevelTrace) {
    for (const char* scene : {"demo", "sun", "teapot"}) {
        SCOPED_TRACE(scene);
        const Verdict v = compareJson(reference(scene), raster(scene, ""));
        EXPECT_EQ(v.status, 0) << v.json["verdict"].dump();
        EXPECT_EQ(v.json["diagnosis"]["undiagnosedPixels"], 0);
    }
    // On the demo the two renderers agree on every pixel within the fail threshold.
    EXPECT_EQ(compareJson(reference("demo"), raster("demo", "")).json["metrics"]["pixelsOverFail"],
              0);
}

TEST(EndToEnd, NoMirrorStencilIsMirrorLeak) {
    expectProtection("demo", "no-mirror-stencil", "mirror_leak");
}

TEST(EndToEnd, NoMirrorStencilInAScreenshotIsMirrorLeakByTheVirtualImages) {
    // An engine's PNG: no AOVs, no metadata; the reference's virtual images tell the leak.
    const Verdict v = compareJson(reference("demo"), raster("demo", "--no-mirror-stencil", ".png"));
    EXPECT_EQ(v.status, 1);
    EXPECT_EQ(dominantClass(v.json), "mirror_leak") << v.json["diagnosis"]["classes"].dump();
    EXPECT_EQ(v.json["test"]["provenanceKnown"], false);
}

TEST(EndToEnd, NoClipPlaneIsReflectionMismatch) {
    expectProtection("behind_mirror", "no-clip-plane", "reflection_mismatch");
}

TEST(EndToEnd, NoCullFlipIsReflectionMismatch) {
    expectProtection("demo", "no-cull-flip", "reflection_mismatch");
}

TEST(EndToEnd, NoDepthResetIsReflectionMismatch) {
    expectProtection("demo", "no-depth-reset", "reflection_mismatch");
}

TEST(EndToEnd, NoShadowStencilIsDoubleBlendWhereTheCasterOverlapsItself) {
    // Every closed caster overlaps itself in its shadow: front and back faces both project.
    expectProtection("sun", "no-shadow-stencil", "double_blend");
    const Verdict v = compareJson(reference("sun"), raster("sun", "--no-shadow-stencil"));
    EXPECT_EQ(v.json["diagnosis"]["doubleBlend"]["histogram"]["2"], pixels(v.json, "double_blend"));
}

TEST(EndToEnd, NoReceiverStencilIsShadowOverhang) {
    expectProtection("sun", "no-receiver-stencil", "shadow_overhang");
    expectProtection("demo", "no-receiver-stencil", "shadow_overhang");
}

TEST(EndToEnd, NoCasterClipIsFalseShadow) {
    // The sun scene's pillar reaches below the table.
    expectProtection("sun", "no-caster-clip", "false_shadow");
}

TEST(EndToEnd, TheNaiveVariantFailsWithTheThreeStencilClasses) {
    const Verdict v = compareJson(reference("demo"), raster("demo", "--variant naive"));
    EXPECT_EQ(v.status, 1);
    for (const char* cls : {"mirror_leak", "double_blend", "shadow_overhang"})
        EXPECT_GT(pixels(v.json, cls), 50u) << cls;
}

TEST(EndToEnd, ADeeperReferenceIsComparedAndReported) {
    const Verdict v = compareJson(reference("teapot", 3), raster("teapot", ""));
    EXPECT_NE(v.status, 2);
    bool noted = false;
    for (const auto& note : v.json["notes"])
        noted = noted || note.get<std::string>().find(
                             "maxDepth differs (3 in the reference, 1 in "
                             "the test)") != std::string::npos;
    EXPECT_TRUE(noted) << v.json["notes"].dump();
}

}  // namespace
