// `stencilref trace` and `bench trace` as a user meets them: bad arguments exit 2 with a message
// that names the problem; a good run writes the image, its AOVs and the JSON figures.

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/aov.h"
#include "core/image.h"
#include "tests/support/run_cli.h"
#include "tests/support/tiny_scene.h"

namespace {

using stencilref::testing::CliRun;

CliRun run(const std::string& arguments) { return stencilref::testing::runCli(arguments); }

std::filesystem::path scratch(const std::string& name) {
    return stencilref::testing::scratchPath("trace_cli_test", name);
}

std::string writeTinyScene() { return stencilref::testing::writeTinyScene("trace_cli_test"); }

struct BadArguments {
    std::string arguments;
    std::string mentions;
};

TEST(TraceCli, BadArgumentsExitTwoWithAClearMessage) {
    const std::string scene = writeTinyScene();
    const std::string out = scratch("bad.exr").string();
    const BadArguments cases[] = {
        {scene + " -o " + out + " --spp 0", "--spp"},
        {scene + " -o " + out + " --spp 5000", "--spp"},
        {scene + " -o " + out + " --max-depth 65", "--max-depth"},
        {scene + " -o " + out + " --max-depth -1", "--max-depth"},
        {scene + " -o " + out + " --threads -2", "--threads"},
        {scene + " -o " + out + " --spp two", "--spp"},
        {scene + " -o " + scratch("bad.jpg").string(), ".exr or .png"},
        {scene + " -o " + out + " --png " + scratch("x.exr").string(), ".png"},
        {scene, "--output"},
        {scratch("missing.json").string() + " -o " + out, "missing.json"},
    };
    for (const BadArguments& c : cases) {
        const CliRun r = run("trace " + c.arguments);
        EXPECT_EQ(r.status, 2) << c.arguments << "\n" << r.out;
        EXPECT_EQ(r.out.rfind("stencilref: error: ", 0), 0u) << r.out;
        EXPECT_NE(r.out.find(c.mentions), std::string::npos) << c.arguments << "\n" << r.out;
    }
}

TEST(TraceCli, WritesTheImageWithAovsAndTheJsonFigures) {
    const std::string scene = writeTinyScene();
    const auto exr = scratch("tiny.exr");
    const auto png = scratch("tiny.png");
    const auto json = scratch("tiny-trace.json");
    std::filesystem::remove(exr);
    const CliRun r = run("trace " + scene + " -o " + exr.string() + " --png " + png.string() +
                         " --layers --virtual --threads 1 --json " + json.string());
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("32x24"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("Mrays/s"), std::string::npos) << r.out;
    const stencilref::Image image = stencilref::readImage(exr);
    for (const char* channel :
         {stencilref::aov::kMirror, stencilref::aov::kBounces, stencilref::aov::kObjectId,
          stencilref::aov::kReceiver, stencilref::aov::kShadow, stencilref::aov::kShadowLayers,
          stencilref::aov::kZ})
        EXPECT_TRUE(image.hasChannel(channel)) << channel;
    EXPECT_TRUE(image.hasChannel(stencilref::aov::virtualChannel(2, 'G')));
    EXPECT_EQ(image.metadata().at(stencilref::aov::kMetaRenderer), "raytrace");
    EXPECT_EQ(image.metadata().at(stencilref::aov::kMetaLayers), "on");
    EXPECT_TRUE(std::filesystem::exists(png));
    std::stringstream text;
    text << std::ifstream(json).rdbuf();
    EXPECT_NE(text.str().find("\"mraysPerSecond\""), std::string::npos) << text.str();
    EXPECT_NE(text.str().find("\"width\": 32"), std::string::npos) << text.str();
}

TEST(BenchTraceCli, WritesItsFiguresAsJsonWithCamelCaseKeys) {
    const std::string scene = writeTinyScene();
    const auto json = scratch("tiny-bench.json");
    std::filesystem::remove(json);
    const CliRun r = run("bench trace " + scene + " --repeat 1 --json " + json.string());
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("ratio ours / bare"), std::string::npos) << r.out;
    std::ifstream in(json);
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_EQ(j.at("width"), 32);
    EXPECT_EQ(j.at("rays").at("primary"), 32 * 24);
    ASSERT_EQ(j.at("runs").size(), 4u);  // 1 and 2 threads, without and with layers
    for (const nlohmann::json& m : j.at("runs")) {
        EXPECT_GT(m.at("oursMraysPerSecond").at("frame").get<double>(), 0.0) << m;
        EXPECT_GT(m.at("bareMraysPerSecond").at("frame").get<double>(), 0.0) << m;
    }
    EXPECT_GT(j.at("buildSeconds").at("oneThread").get<double>(), 0.0);
    EXPECT_GT(j.at("ratioOursOverBareTwoThreads").get<double>(), 0.0);
    // camelCase throughout: no key spelt with an underscore.
    const auto checkKeys = [](const nlohmann::json& value, const auto& self) -> void {
        if (value.is_array())
            for (const nlohmann::json& item : value) self(item, self);
        if (!value.is_object()) return;
        for (const auto& [key, item] : value.items()) {
            EXPECT_EQ(key.find('_'), std::string::npos) << key;
            self(item, self);
        }
    };
    checkKeys(j, checkKeys);
}

}  // namespace
