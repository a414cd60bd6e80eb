// The stencilref executable as a user meets it: exit codes, the one-line error format, `info`,
// the conventions of every JSON output and of --help (docs/cli.md).

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scenes/limits.h"
#include "tests/support/run_cli.h"
#include "tests/support/tiny_scene.h"

namespace {

using stencilref::testing::CliRun;

CliRun run(const std::string& arguments) { return stencilref::testing::runCli(arguments); }

std::filesystem::path scratch(const std::string& name) {
    return stencilref::testing::scratchPath("cli_test", name);
}

const std::string kScenes = std::string(STENCILREF_SOURCE_DIR) + "/scenes/";

std::string tinyScene() { return stencilref::testing::writeTinyScene("cli_test"); }

/// Adds to `bad` the path of every key in `j`, at any depth, that is not camelCase.
void collectNonCamelCaseKeys(const nlohmann::json& j, const std::string& at,
                             std::vector<std::string>& bad) {
    static const std::regex kCamelCase("[a-z][A-Za-z0-9]*");
    if (j.is_object()) {
        for (const auto& [key, value] : j.items()) {
            if (!std::regex_match(key, kCamelCase) || key.find('_') != std::string::npos)
                bad.push_back(at + "/" + key);
            collectNonCamelCaseKeys(value, at + "/" + key, bad);
        }
    } else if (j.is_array()) {
        for (std::size_t i = 0; i < j.size(); ++i)
            collectNonCamelCaseKeys(j[i], at + "/" + std::to_string(i), bad);
    }
}

/// The keys of `j`, at any depth, that are not camelCase, as JSON pointers.
std::vector<std::string> nonCamelCaseKeys(const nlohmann::json& j) {
    std::vector<std::string> bad;
    collectNonCamelCaseKeys(j, "", bad);
    return bad;
}

nlohmann::json readJson(const std::filesystem::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

TEST(Cli, VersionAndHelpExitZero) {
    const CliRun version = run("--version");
    EXPECT_EQ(version.status, 0);
    EXPECT_EQ(version.out.rfind("stencilref ", 0), 0u) << version.out;
    const CliRun help = run("--help");
    EXPECT_EQ(help.status, 0);
    EXPECT_NE(help.out.find("info"), std::string::npos);
    EXPECT_NE(help.out.find("Exit codes"), std::string::npos);
}

TEST(Cli, UsageErrorsExitTwoWithOneErrorLine) {
    const CliRun none = run("");
    EXPECT_EQ(none.status, 2) << none.out;
    const CliRun unknown = run("frobnicate");
    EXPECT_EQ(unknown.status, 2) << unknown.out;
    EXPECT_EQ(unknown.out.rfind("stencilref: error: ", 0), 0u) << unknown.out;
    const CliRun missingArgument = run("info");
    EXPECT_EQ(missingArgument.status, 2) << missingArgument.out;
}

TEST(Cli, InfoDescribesTheDemoScene) {
    const CliRun r = run("info '" + kScenes + "demo.json'");
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("mirrors    mirror"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("receivers  ground"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("casters    crate"), std::string::npos) << r.out;
}

TEST(Cli, InfoJsonCountsTrianglesOfEachObject) {
    const CliRun r = run("info '" + kScenes + "demo.json' --json -");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = nlohmann::json::parse(r.out);
    // A 10 × 10 grid is 200 triangles, a quad 2, a box 12.
    EXPECT_EQ(j["objects"][0]["triangles"], 200);
    EXPECT_EQ(j["objects"][1]["triangles"], 2);
    EXPECT_EQ(j["objects"][2]["triangles"], 12);
    EXPECT_EQ(j["triangles"], 214);
    EXPECT_EQ(j["mirrors"], nlohmann::json::array({"mirror"}));
}

TEST(Cli, BadSceneExitsTwoWithFilePointerAndMessage) {
    const auto path = scratch("bad_box.json");
    std::ofstream(path) << R"({"camera": {"eye": [0, 1, -5], "target": [0, 0, 0]},
        "objects": [{"mesh": {"type": "quad"}}, {"mesh": {"type": "quad"}},
                    {"mesh": {"type": "box", "size": [1, -2, 1]}}]})";
    const CliRun r = run("info '" + path.string() + "'");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "stencilref: error: " + path.string() +
                         ": /objects/2/mesh/size: expected 3 positive numbers at most 1e6, got "
                         "[1,-2,1]\n");
}

TEST(Cli, MissingSceneFileExitsTwo) {
    const CliRun r = run("info no-such-scene.json");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "stencilref: error: no-such-scene.json: no such file\n");
}

TEST(Cli, InfoJsonFileIsWrittenWhole) {
    const auto path = scratch("demo.info.json");
    std::filesystem::remove(path);
    const CliRun r = run("info '" + kScenes + "demo.json' --json '" + path.string() + "'");
    ASSERT_EQ(r.status, 0) << r.out;
    std::ifstream in(path);
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j["camera"]["width"], 640);
    // Nothing but the file itself is left in the folder (no temporary names).
    for (const auto& entry : std::filesystem::directory_iterator(path.parent_path()))
        EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos);
}

TEST(Cli, CamelCaseCheckFindsSnakeCaseKeysAtAnyDepth) {
    const auto j = nlohmann::json::parse(
        R"({"okKey": [{"deep_key": 1}], "alsoOk": {"inner": {"Upper": 2}}, "fine2": null})");
    EXPECT_EQ(nonCamelCaseKeys(j),
              (std::vector<std::string>{"/alsoOk/inner/Upper", "/okKey/0/deep_key"}));
}

TEST(Cli, InfoJsonKeysAreCamelCase) {
    for (const char* scene : {"demo.json", "sun.json", "teapot.json"}) {
        const CliRun r = run("info '" + kScenes + scene + "' --json -");
        ASSERT_EQ(r.status, 0) << r.out;
        const auto j = nlohmann::json::parse(r.out);
        EXPECT_EQ(nonCamelCaseKeys(j), std::vector<std::string>{}) << scene;
        EXPECT_TRUE(j["camera"].contains("fovYDeg")) << r.out;
        EXPECT_TRUE(j["objects"][0].contains("castsShadow")) << r.out;
    }
}

TEST(Cli, TraceJsonKeysAreCamelCase) {
    const auto json = scratch("tiny.trace.json");
    const CliRun r = run("trace '" + tinyScene() + "' -o '" + scratch("tiny.trace.exr").string() +
                         "' --layers --virtual --threads 1 --json '" + json.string() + "'");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = readJson(json);
    EXPECT_EQ(nonCamelCaseKeys(j), std::vector<std::string>{}) << j.dump(2);
    EXPECT_EQ(j["maxDepth"], 4);
    EXPECT_EQ(j["png"], nullptr);
    EXPECT_EQ(j["rays"]["total"],
              j["rays"]["primary"].get<double>() + j["rays"]["shadow"].get<double>() +
                  j["rays"]["reflection"].get<double>() + j["rays"]["virtual"].get<double>());
    for (const char* key : {"buildSeconds", "renderSeconds", "mraysPerSecond", "embreeBytes"})
        EXPECT_TRUE(j[key].is_number()) << key;
}

TEST(Cli, RasterJsonKeysAreCamelCase) {
    const auto json = scratch("tiny.raster.json");
    const auto png = scratch("tiny.raster.png");
    const CliRun r = run("raster '" + tinyScene() + "' -o '" + scratch("tiny.raster.exr").string() +
                         "' --png '" + png.string() + "' --no-clip-plane --threads 1 --json '" +
                         json.string() + "'");
    ASSERT_EQ(r.status, 0) << r.out;
    const auto j = readJson(json);
    EXPECT_EQ(nonCamelCaseKeys(j), std::vector<std::string>{}) << j.dump(2);
    EXPECT_EQ(j["width"], 32);
    EXPECT_EQ(j["png"], png.string());
    EXPECT_EQ(j["toggles"], nlohmann::json::array({"no-clip-plane"}));
    EXPECT_TRUE(j["glRenderer"].is_string());
    EXPECT_EQ(j["metadata"]["renderer"], "raster");
    EXPECT_EQ(j["variant"], "no-clip-plane");
    // Pass timings are bench raster's: without a glFinish per pass they would mislead.
    EXPECT_FALSE(j.contains("passes"));
}

TEST(Cli, RasterMissingSceneExitsTwoNamingTheFile) {
    const std::string missing = scratch("no-such-scene.json").string();
    const CliRun r = run("raster '" + missing + "' -o '" + scratch("x.exr").string() + "'");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(r.out.rfind("stencilref: error: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find(missing), std::string::npos) << r.out;
}

TEST(Cli, OptionsOutOfRangeExitTwoNamingTheOption) {
    using stencilref::scenes::kMaxMirrorDepth;
    using stencilref::scenes::kMaxSpp;
    const std::string scene = "'" + tinyScene() + "' -o '" + scratch("range.exr").string() + "'";
    const struct {
        std::string arguments;
        std::string option;
    } cases[] = {
        {"trace " + scene + " --spp " + std::to_string(kMaxSpp + 1), "--spp"},
        {"trace " + scene + " --max-depth " + std::to_string(kMaxMirrorDepth + 1), "--max-depth"},
        {"raster " + scene + " --spp 0", "--spp"},
        {"raster " + scene + " --spp " + std::to_string(kMaxSpp + 1), "--spp"},
        {"raster " + scene + " --threads -1", "--threads"},
        // One range for every --threads: a huge count is refused, not passed to TBB.
        {"trace " + scene + " --threads 100000", "--threads"},
        {"compare '" + kScenes + "textures/grass.png' '" + kScenes +
             "textures/grass.png' --threads 100000",
         "--threads"},
        {"validate . --out x --threads 100000", "--threads"},
        {"raster " + scene + " --variant fancy", "--variant"},
    };
    for (const auto& c : cases) {
        const CliRun r = run(c.arguments);
        EXPECT_EQ(r.status, 2) << c.arguments << "\n" << r.out;
        EXPECT_EQ(r.out.rfind("stencilref: error: " + c.option, 0), 0u) << r.out;
    }
}

std::string readAll(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Cli, NoOutputMayBeAnInputOfTheRun) {
    // The scene itself, under another spelling, and a texture the scene reads.
    const auto dir = scratch("inputs");
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir / "textures");
    std::filesystem::copy_file(kScenes + "demo.json", dir / "demo.json");
    for (const char* t : {"grass.png", "crate.png"})
        std::filesystem::copy_file(kScenes + "textures/" + t, dir / "textures" / t);
    const std::string scene = (dir / "demo.json").string();
    const std::string before = readAll(scene), texture = readAll(dir / "textures/grass.png");
    const std::string cases[] = {
        "info '" + scene + "' --json '" + (dir / "." / "demo.json").string() + "'",
        "trace '" + scene + "' -o '" + (dir / "out.exr").string() + "' --png '" +
            (dir / "textures/grass.png").string() + "'",
        "raster '" + scene + "' -o '" + (dir / "out.exr").string() + "' --json '" + scene + "'",
    };
    for (const std::string& c : cases) {
        const CliRun r = run(c);
        EXPECT_EQ(r.status, 2) << c << "\n" << r.out;
        EXPECT_NE(r.out.find("is also an input"), std::string::npos) << r.out;
    }
    EXPECT_EQ(readAll(scene), before);
    EXPECT_EQ(readAll(dir / "textures/grass.png"), texture);
    EXPECT_FALSE(std::filesystem::exists(dir / "out.exr"));  // nothing was written at all
}

TEST(Cli, AnUnwritableOutputStopsTheRunBeforeAnyOtherIsReplaced) {
    const auto out = scratch("kept.exr");
    { std::ofstream(out) << "an earlier result"; }
    const CliRun r = run("trace '" + tinyScene() + "' -o '" + out.string() + "' --json '" +
                         scratch("no-such-folder/x.json").string() + "'");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(readAll(out), "an earlier result");
}

TEST(Cli, TheMemoryLimitRefusesAFrameBeforeItIsMadeAndReadsSizes) {
    const std::string scene = "'" + tinyScene() + "' -o '" + scratch("memory.exr").string() + "'";
    // The tiny scene's meshes take a few KiB; its 32 × 24 frame about 70 KiB in the ray
    // tracer, 120 KiB in the rasterizer.
    for (const char* command : {"trace ", "raster "}) {
        const CliRun r = run(command + scene + " --memory-limit 40K");
        EXPECT_EQ(r.status, 2) << r.out;
        EXPECT_NE(r.out.find("over the memory limit of 40 KiB"), std::string::npos) << r.out;
        EXPECT_EQ(run(command + scene + " --memory-limit 1M").status, 0);
    }
    for (const char* bad : {"abc", "-1G", "12X", "0", "1e30T"}) {
        const CliRun r = run("trace " + scene + " --memory-limit " + bad);
        EXPECT_EQ(r.status, 2) << bad << "\n" << r.out;
        EXPECT_EQ(r.out.rfind("stencilref: error: --memory-limit", 0), 0u) << r.out;
    }
}

TEST(Cli, HelpGivesTheDefaultOfEveryOption) {
    // CLI11 shows a captured default as TYPE=VALUE; flags and options without one say
    // "default: ..." in their description; required ones have none.
    static const std::regex kDefault(R"(\S=\S|default: |REQUIRED)");
    for (const char* command :
         {"info", "export", "trace", "raster", "compare", "validate", "merge"}) {
        const CliRun r = run(std::string(command) + " --help");
        ASSERT_EQ(r.status, 0) << r.out;
        // One entry per option: its first line starts with "  -", continuations with spaces.
        std::vector<std::string> entries;
        std::istringstream lines(r.out.substr(r.out.find("Options:")));
        for (std::string line; std::getline(lines, line);) {
            if (line.rfind("  -", 0) == 0)
                entries.push_back(line);
            else if (!entries.empty() && line.rfind("   ", 0) == 0)
                entries.back() += line;
        }
        ASSERT_GT(entries.size(), 1u) << r.out;
        for (const std::string& e : entries) {
            if (e.find("--help") != std::string::npos) continue;
            EXPECT_TRUE(std::regex_search(e, kDefault)) << command << ": " << e;
        }
    }
}

}  // namespace
