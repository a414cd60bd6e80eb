// The stencilref executable as a user meets it: exit codes, the one-line error format, `info`.

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace {

struct CliRun {
    int status = -1;
    std::string out;  // stdout and stderr together, in order
};

/// Runs the CLI with `arguments` (shell words) and collects its output and exit status.
CliRun run(const std::string& arguments) {
    const std::string command = std::string("'") + STENCILREF_CLI + "' " + arguments + " 2>&1";
    CliRun r;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buffer{};
    while (std::fgets(buffer.data(), int(buffer.size()), pipe)) r.out += buffer.data();
    const int raw = pclose(pipe);
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    return r;
}

std::filesystem::path scratch(const std::string& name) {
    const auto dir = std::filesystem::path(STENCILREF_TEST_OUTPUT_DIR) / "cli_test";
    std::filesystem::create_directories(dir);
    return dir / name;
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
