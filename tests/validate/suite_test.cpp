// The suite runner: which scenes a run takes (folders, shards, globs), how a row is judged
// against its expectation, and the command end to end on small scenes written here: a scene
// that passes, one whose naive variant must show a class, a broken scene that errors without
// stopping the others, shards that merge into the whole run, and a user's own images.

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"
#include "tests/support/run_cli.h"
#include "validate/validate.h"

namespace stencilref::validate {
namespace {
namespace fs = std::filesystem;
using testing::runCli;

fs::path scratch(const std::string& name) { return testing::scratchPath("validate_suite", name); }

void writeText(const fs::path& path, const std::string& text) {
    fs::create_directories(path.parent_path());
    std::ofstream(path) << text;
}

nlohmann::json readJson(const fs::path& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
}

TEST(Glob, MatchesAsAShellDoes) {
    EXPECT_TRUE(globMatch("*", ""));
    EXPECT_TRUE(globMatch("mirror-*", "mirror-from-behind"));
    EXPECT_FALSE(globMatch("mirror-*", "teapot-mirror"));
    EXPECT_TRUE(globMatch("*mirror*", "teapot-mirror"));
    EXPECT_TRUE(globMatch("d?mo", "demo"));
    EXPECT_FALSE(globMatch("d?mo", "dmo"));
    EXPECT_TRUE(globMatch("[st]un", "sun"));
    EXPECT_TRUE(globMatch("[a-c]x", "bx"));
    EXPECT_FALSE(globMatch("[!s]un", "sun"));
    EXPECT_TRUE(globMatch("[!s]un", "run"));
    EXPECT_FALSE(globMatch("demo", "demo2"));
    EXPECT_TRUE(globMatch("**a**", "a"));
}

TEST(Shards, RoundRobinOverTheSortedListCoversEverySceneOnce) {
    std::vector<fs::path> scenes;
    for (const char* s : {"a", "b", "c", "d", "e", "f", "g"}) scenes.emplace_back(s);
    EXPECT_EQ(shardScenes(scenes, {1, 3}), (std::vector<fs::path>{"a", "d", "g"}));
    EXPECT_EQ(shardScenes(scenes, {2, 3}), (std::vector<fs::path>{"b", "e"}));
    EXPECT_EQ(shardScenes(scenes, {3, 3}), (std::vector<fs::path>{"c", "f"}));
    EXPECT_EQ(shardScenes(scenes, {1, 1}), scenes);
    EXPECT_EQ(shardScenes(scenes, {8, 8}), std::vector<fs::path>{});
}

TEST(Scenes, AFolderGivesItsJsonFilesSortedAndOnce) {
    const fs::path dir = scratch("list");
    fs::remove_all(dir);
    for (const char* name : {"b.json", "a.json", "notes.txt", "sub/c.json"})
        writeText(dir / name, "{}");
    const std::vector<fs::path> scenes = listScenes({dir, dir / "a.json"});
    ASSERT_EQ(scenes.size(), 2u);
    EXPECT_EQ(scenes[0].filename(), "a.json");
    EXPECT_EQ(scenes[1].filename(), "b.json");
    EXPECT_THROW(listScenes({dir / "missing.json"}), Error);
}

/// A 96 × 72 scene: a floor receiver under a box, lit by a directional light, and a mirror
/// behind; its naive variant leaks the reflection, blends the box's shadow twice and lets it
/// hang off the floor. `expect` is the scene's expect block.
std::string smallScene(const std::string& expect) {
    return R"({
  "camera": {"eye": [0, 2, -5], "target": [0, 0.5, 0], "width": 96, "height": 72},
  "lights": [{"type": "directional", "direction": [0.3, -1, 0.4]}],
  "shadow": {"light": 0},
  "objects": [
    {"name": "floor", "mesh": {"type": "quad", "size": [4, 4]}, "receiver": true,
     "transform": {"rotate_deg": [-90, 0, 0]}},
    {"name": "mirror", "mesh": {"type": "quad", "size": [3, 2]}, "mirror": true,
     "transform": {"rotate_deg": [0, 180, 0], "translate": [0, 1, 2]}},
    {"name": "box", "mesh": {"type": "box"}, "transform": {"translate": [0, 0.5, 0]}}
  ],
  "expect": )" +
           expect + "\n}\n";
}

TEST(Validate, PassLeakAndErrorRowsWithTheirExitCodes) {
    const fs::path dir = scratch("suite");
    fs::remove_all(dir);
    writeText(
        dir / "good.json",
        smallScene(
            R"({"stencil": "pass", "naive": ["mirror_leak", "double_blend", "shadow_overhang"]})"));
    const fs::path out = scratch("suite-out");
    fs::remove_all(out);
    auto r = runCli("validate '" + dir.string() + "' --out '" + out.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    auto report = readJson(out / "report.json");
    ASSERT_EQ(report["rows"].size(), 2u) << report.dump(2);
    EXPECT_EQ(report["rows"][0]["variant"], "naive");
    EXPECT_EQ(report["rows"][0]["status"], "pass") << report["rows"][0].dump(2);
    EXPECT_EQ(report["rows"][1]["variant"], "stencil");
    for (const char* file : {"index.html", "junit.xml", "summary.md", "good/0/reference.exr",
                             "good/0/naive.classes.png"})
        EXPECT_TRUE(fs::exists(out / file)) << file;

    // Expecting the wrong class fails the row and the run; a broken scene errors, the good
    // one still runs.
    writeText(dir / "wrong.json", smallScene(R"({"naive": ["false_shadow", "double_blend"]})"));
    writeText(dir / "broken.json", "{\"camera\": 1}");
    r = runCli("validate '" + dir.string() + "' --out '" + out.string() + "'");
    EXPECT_EQ(r.status, 2) << r.out;
    report = readJson(out / "report.json");
    std::map<std::string, std::string> status;
    for (const auto& row : report["rows"])
        status[row["scene"].get<std::string>() + "/" + row["variant"].get<std::string>()] =
            row["status"];
    EXPECT_EQ(status["broken/-"], "error");
    EXPECT_EQ(status["good/naive"], "pass");
    EXPECT_EQ(status["wrong/naive"], "fail");
    r = runCli("validate '" + dir.string() + "' --out '" + out.string() + "' --only 'w*'");
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("not caught: false_shadow (0 px)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("unexpected: mirror_leak"), std::string::npos) << r.out;
}

TEST(Validate, ShardsMergeIntoTheWholeRun) {
    const fs::path dir = scratch("shards");
    fs::remove_all(dir);
    for (const char* name : {"one", "two", "three"})
        writeText(dir / (std::string(name) + ".json"), smallScene(R"({"stencil": "pass"})"));
    const fs::path whole = scratch("shards-whole"), a = scratch("shard-a"), b = scratch("shard-b"),
                   merged = scratch("shards-merged");
    for (const fs::path& p : {whole, a, b, merged}) fs::remove_all(p);
    ASSERT_EQ(
        runCli("validate '" + dir.string() + "' -q --jobs 2 --out '" + whole.string() + "'").status,
        0);
    ASSERT_EQ(
        runCli("validate '" + dir.string() + "' -q --shard 1/2 --out '" + a.string() + "'").status,
        0);
    ASSERT_EQ(
        runCli("validate '" + dir.string() + "' -q --shard 2/2 --out '" + b.string() + "'").status,
        0);
    auto gap = runCli("merge '" + a.string() + "' --out '" + merged.string() + "'");
    EXPECT_EQ(gap.status, 2);
    EXPECT_NE(gap.out.find("in no shard"), std::string::npos) << gap.out;
    auto r = runCli("merge '" + a.string() + "' '" + b.string() + "' -q --out '" + merged.string() +
                    "'");
    ASSERT_EQ(r.status, 0) << r.out;
    auto rowsOf = [](const fs::path& p) {
        nlohmann::json rows = readJson(p / "report.json")["rows"];
        for (auto& row : rows) row.erase("seconds");
        return rows;
    };
    EXPECT_EQ(rowsOf(merged), rowsOf(whole));
    EXPECT_TRUE(fs::exists(merged / "three/0/stencil.png"));
}

TEST(Validate, AUsersImagesAreJudgedAndAMissingOneIsAnError) {
    const fs::path dir = scratch("user");
    fs::remove_all(dir);
    writeText(
        dir / "scene.json",
        smallScene(
            R"({"stencil": "pass", "naive": ["mirror_leak", "double_blend", "shadow_overhang"]})"));
    const fs::path images = scratch("user-images"), out = scratch("user-out");
    fs::remove_all(images);
    fs::remove_all(out);
    fs::create_directories(images);
    auto r = runCli("validate '" + dir.string() + "' -q --test '" + images.string() + "' --out '" +
                    out.string() + "'");
    EXPECT_EQ(r.status, 2) << r.out;
    // The user's "engine" is the rasterizer; its naive PNG must show the leak, the double
    // blending and the overhang.
    ASSERT_EQ(runCli("raster '" + (dir / "scene.json").string() + "' -o '" +
                     (images / "scene.exr").string() + "'")
                  .status,
              0);
    ASSERT_EQ(runCli("raster '" + (dir / "scene.json").string() + "' --variant naive -o '" +
                     (images / "scene.naive.png").string() + "'")
                  .status,
              0);
    r = runCli("validate '" + dir.string() + "' -q --test '" + images.string() + "' --out '" +
               out.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    const auto report = readJson(out / "report.json");
    ASSERT_EQ(report["rows"].size(), 2u);
    EXPECT_TRUE(report["settings"]["testMode"].get<bool>());
    // A sub-pixel precision given to validate is in every row's compare command, so that the
    // command reproduces the row's comparison.
    r = runCli("validate '" + dir.string() + "' -q --subpixel-bits 6 --test '" + images.string() +
               "' --out '" + out.string() + "'");
    EXPECT_EQ(r.status, 0) << r.out;
    const auto subpixelReport = readJson(out / "report.json");
    for (const auto& row : subpixelReport["rows"]) {
        const auto& commands = row["commands"];
        ASSERT_FALSE(commands.empty());
        EXPECT_NE(commands.back().get<std::string>().find(" --subpixel-bits 6"), std::string::npos)
            << commands.back();
    }
}

std::string readBytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Determinism across processes and thread counts: two runs of the same scene, one thread and
// one job against two of each, in two processes, give the same report.json but for the clock;
// and the same report read by `merge` in two processes gives the same bytes in every file.
TEST(Validate, SameScenesSameReportWhateverTheProcessAndThreads) {
    const fs::path dir = scratch("same");
    fs::remove_all(dir);
    writeText(dir / "good.json", smallScene(R"({"stencil": "pass", "naive": ["mirror_leak"]})"));
    const fs::path one = scratch("same-1"), two = scratch("same-2"), mergedA = scratch("same-ma"),
                   mergedB = scratch("same-mb");
    for (const fs::path& p : {one, two, mergedA, mergedB}) fs::remove_all(p);
    ASSERT_NE(runCli("validate '" + dir.string() + "' -q --jobs 1 --threads 1 --out '" +
                     one.string() + "'")
                  .status,
              2);
    ASSERT_NE(runCli("validate '" + dir.string() + "' -q --jobs 2 --threads 2 --out '" +
                     two.string() + "'")
                  .status,
              2);
    const auto withoutClock = [](const fs::path& p) {
        nlohmann::json report = readJson(p / "report.json");
        for (auto& row : report["rows"]) row.erase("seconds");
        for (const char* key :
             {"totalSeconds", "cpuSeconds", "slowestScene", "slowestSeconds", "startedAt"})
            report.erase(key);
        return report;
    };
    EXPECT_EQ(withoutClock(one), withoutClock(two));
    EXPECT_EQ(readBytes(one / "good/0/naive.diff.png"), readBytes(two / "good/0/naive.diff.png"));

    ASSERT_NE(runCli("merge '" + one.string() + "' -q --out '" + mergedA.string() + "'").status, 2);
    ASSERT_NE(runCli("merge '" + one.string() + "' -q --out '" + mergedB.string() + "'").status, 2);
    for (const char* file : {"report.json", "index.html", "junit.xml", "summary.md"}) {
        const std::string a = readBytes(mergedA / file);
        EXPECT_FALSE(a.empty()) << file;
        EXPECT_EQ(a, readBytes(mergedB / file)) << file;
    }
}

// The goldens' tolerant path: a golden made on another CPU ISA (faked in its metadata) is held
// against the fresh reference within the thresholds, not bit for bit; it passes as it is, and
// fails once its colour is changed by more than the fail threshold.
TEST(Validate, AGoldenOfAnotherIsaIsComparedWithinTheThresholds) {
    const fs::path dir = scratch("golden-isa");
    fs::remove_all(dir);
    writeText(dir / "scene.json", smallScene(R"({"stencil": "pass"})"));
    const fs::path goldens = scratch("golden-isa-goldens"), out = scratch("golden-isa-out");
    fs::remove_all(goldens);
    fs::remove_all(out);
    const std::string validate = "validate '" + dir.string() + "' -q --goldens '" +
                                 goldens.string() + "' --out '" + out.string() + "' ";
    ASSERT_EQ(runCli(validate + "--update-goldens").status, 0);
    const fs::path golden = goldens / "scene.0.exr";
    Image image = readImage(golden);
    const std::string isa = image.metadata().at(aov::kMetaCpuIsa);
    image.metadata()[aov::kMetaCpuIsa] = "another-isa";
    writeImage(image, golden);

    auto r = runCli(validate + "--check-goldens");
    EXPECT_EQ(r.status, 0) << r.out;
    auto check = readJson(out / "report.json")["goldens"];
    ASSERT_EQ(check.size(), 1u);
    EXPECT_FALSE(check[0]["exact"].get<bool>());
    EXPECT_EQ(check[0]["status"], "pass") << check.dump(2);
    EXPECT_NE(check[0]["why"].get<std::string>().find("another-isa"), std::string::npos);
    EXPECT_NE(check[0]["why"].get<std::string>().find(isa), std::string::npos);

    // Every pixel's red 0.1 higher (linear): far beyond 3/255 in sRGB wherever it is lit.
    for (float& red : image.channel("R")) red += 0.1f;
    writeImage(image, golden);
    r = runCli(validate + "--check-goldens");
    EXPECT_NE(r.status, 0) << r.out;
    check = readJson(out / "report.json")["goldens"];
    ASSERT_EQ(check.size(), 1u);
    EXPECT_FALSE(check[0]["exact"].get<bool>());
    EXPECT_EQ(check[0]["status"], "fail") << check.dump(2);
}

TEST(Validate, BadOptionsExitTwo) {
    const fs::path out = scratch("bad-out");
    EXPECT_EQ(runCli("validate no-such-dir --out '" + out.string() + "'").status, 2);
    EXPECT_EQ(runCli("validate . --out '" + out.string() + "' --shard 0/2").status, 2);
    EXPECT_EQ(runCli("validate . --out '" + out.string() + "' --shard 3/2").status, 2);
    EXPECT_EQ(runCli("validate . --out '" + out.string() + "' --shard x").status, 2);
    EXPECT_EQ(runCli("validate . --out '" + out.string() + "' --jobs -1").status, 2);
    EXPECT_EQ(
        runCli("validate . --out '" + out.string() + "' --check-goldens --update-goldens").status,
        2);
}

}  // namespace
}  // namespace stencilref::validate
