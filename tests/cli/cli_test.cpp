// The stencilref executable as a user meets it: exit codes, the one-line error format, `info`.

#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_cli.h"

namespace {

using stencilref::testing::CliRun;

CliRun run(const std::string& arguments) { return stencilref::testing::runCli(arguments); }

std::filesystem::path scratch(const std::string& name) {
    return stencilref::testing::scratchPath("cli_test", name);
}

const std::string kScenes = std::string(STENCILREF_SOURCE_DIR) + "/scenes/";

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
                         ": /objects/2/mesh/size: expected 3 positive numbers at most 1e+06, got "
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

}  // namespace
