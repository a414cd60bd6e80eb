// `stencilref export` as a user runs it: the formats, the errors, and the round trip through a
// scene file whose meshes are the export's glTF meshes, which both renderers must draw to the
// same bits as the original scene.

#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "core/image.h"
#include "tests/support/run_cli.h"

namespace stencilref {
namespace {

using nlohmann::json;
using testing::runCli;
using testing::scratchPath;
using testing::shellWord;

const std::filesystem::path kScenes = std::filesystem::path(STENCILREF_SOURCE_DIR) / "scenes";

std::string readText(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// `scene` with every object's mesh replaced by its mesh in `gltf` (no transform: the export is
/// world space) and its texture paths made absolute, written beside the export.
std::filesystem::path reimportedScene(const std::string& scene, const std::filesystem::path& gltf) {
    json j = json::parse(readText(kScenes / (scene + ".json")));
    for (json& o : j["objects"]) {
        o["mesh"] = {{"type", "gltf"},
                     {"file", gltf.filename().string()},
                     {"mesh", o["name"].get<std::string>()}};
        o.erase("transform");
    }
    if (j.contains("materials"))
        for (auto& [name, m] : j["materials"].items())
            if (m.contains("texture"))
                m["texture"] = (kScenes / m["texture"].get<std::string>()).string();
    const auto path = gltf.parent_path() / (scene + "-from-gltf.json");
    std::ofstream(path) << j.dump(2);
    return path;
}

/// Every channel of two EXRs, bit for bit.
void expectSamePixels(const std::filesystem::path& a, const std::filesystem::path& b) {
    const Image x = readImage(a), y = readImage(b);
    ASSERT_EQ(x.width(), y.width());
    ASSERT_EQ(x.height(), y.height());
    ASSERT_EQ(x.channelNames(), y.channelNames());
    for (std::size_t c = 0; c < x.channelNames().size(); ++c) {
        const auto p = x.channel(c), q = y.channel(c);
        EXPECT_EQ(std::memcmp(p.data(), q.data(), p.size() * sizeof(float)), 0)
            << x.channelNames()[c] << " differs between " << a << " and " << b;
    }
}

class ExportRoundTrip : public ::testing::TestWithParam<std::string> {};

TEST_P(ExportRoundTrip, TheReimportedExportRendersTheSameBitsInBothRenderers) {
    const std::string scene = GetParam();
    const auto glb = scratchPath("export_cli", scene + ".glb");
    const auto original = kScenes / (scene + ".json");
    const auto run =
        runCli("export " + shellWord(original.string()) + " -o " + shellWord(glb.string()));
    ASSERT_EQ(run.status, 0) << run.out;
    const auto copy = reimportedScene(scene, glb);
    for (const std::string renderer : {"trace", "raster"}) {
        const auto a = scratchPath("export_cli", scene + "." + renderer + ".original.exr");
        const auto b = scratchPath("export_cli", scene + "." + renderer + ".gltf.exr");
        ASSERT_EQ(
            runCli(renderer + " " + shellWord(original.string()) + " -o " + shellWord(a.string()))
                .status,
            0);
        const auto r =
            runCli(renderer + " " + shellWord(copy.string()) + " -o " + shellWord(b.string()));
        ASSERT_EQ(r.status, 0) << r.out;
        expectSamePixels(a, b);
    }
}

// The demo (textures, a mirror, shadows) and a teapot (the built-in mesh no engine can rebuild).
INSTANTIATE_TEST_SUITE_P(Scenes, ExportRoundTrip, ::testing::Values("demo", "teapot-shadow-point"));

TEST(ExportCli, WritesEachFormatAndRefusesOthers) {
    const auto scene = shellWord((kScenes / "demo.json").string());
    for (const std::string ext : {".gltf", ".glb", ".obj"}) {
        const auto out = scratchPath("export_cli", "formats" + ext);
        std::filesystem::remove(out);
        const auto r = runCli("export " + scene + " -o " + shellWord(out.string()));
        EXPECT_EQ(r.status, 0) << r.out;
        EXPECT_TRUE(std::filesystem::exists(out)) << ext;
    }
    const auto bad =
        runCli("export " + scene + " -o " + shellWord(scratchPath("export_cli", "x.fbx").string()));
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.out.find("stencilref: error:"), std::string::npos) << bad.out;
}

TEST(ExportCli, ABadSceneLeavesAnExistingOutputAlone) {
    const auto out = scratchPath("export_cli", "kept.glb");
    std::ofstream(out) << "before";
    const auto scene = scratchPath("export_cli", "broken.json");
    std::ofstream(scene)
        << R"({"format": 1, "camera": {"eye": [0, 0, -5], "target": [0, 0, 0]}, "objects": [{"mesh": {"type": "gltf", "file": "none.glb"}}]})";
    const auto r = runCli("export " + shellWord(scene.string()) + " -o " + shellWord(out.string()));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.out.find("/objects/0/mesh/file: glTF file"), std::string::npos) << r.out;
    EXPECT_EQ(readText(out), "before");
}

}  // namespace
}  // namespace stencilref
