// The positional tolerance against a rasterizer at GL's minimum precision: every bundled scene's
// stencil variant and each stencil breakage rendered with 4 sub-pixel bits
// (RasterConfig::subpixelBits), written as colour-only PNG screenshots, and judged by
// `validate --test` as a user's engine would be. Every stencil row must pass from PNG and every
// breakage be caught with the class its scene expects (no mirror stencil: mirror_leak, no
// shadow stencil: double_blend, no receiver stencil: shadow_overhang, naive: all three).

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/image.h"
#include "raster/raster.h"
#include "scenes/scenes.h"
#include "tests/support/run_cli.h"
#include "validate/expectations.h"

namespace stencilref {
namespace {

namespace fs = std::filesystem;

/// The variants rendered: the technique complete and the three stencil protections' breakages.
const std::set<std::string> kVariants = {"stencil", "naive", "no-mirror-stencil",
                                         "no-shadow-stencil", "no-receiver-stencil"};

TEST(SubpixelSuite, AtFourBitsEveryStencilRowPassesAndEveryBreakageIsCaughtFromPng) {
    const fs::path scenesDir = fs::path(STENCILREF_SOURCE_DIR) / "scenes";
    const fs::path dir = testing::scratchPath("subpixel_suite", "png");
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::vector<fs::path> files;
    for (const auto& entry : fs::directory_iterator(scenesDir))
        if (entry.path().extension() == ".json") files.push_back(entry.path());
    std::sort(files.begin(), files.end());
    ASSERT_FALSE(files.empty());

    std::size_t rendered = 0;
    for (const fs::path& file : files) {
        const scenes::Scene scene = scenes::loadScene(file);
        std::set<std::string> variants = {"stencil"};
        for (const validate::ExpectationSet& set : validate::readExpectations(scene))
            for (const validate::VariantExpectation& v : set.expect)
                if (kVariants.count(v.variant)) variants.insert(v.variant);
        raster::Rasterizer rasterizer(scene, 1);
        for (const std::string& variant : variants) {
            raster::RasterConfig config;
            config.protections = *raster::protectionsFromName(variant);
            config.subpixelBits = 4;
            const std::string stem =
                file.stem().string() + (variant == "stencil" ? "" : "." + variant);
            writeImage(rasterizer.render(config), dir / (stem + ".png"));
            ++rendered;
        }
    }
    EXPECT_GE(rendered, files.size());

    const fs::path out = testing::scratchPath("subpixel_suite", "report");
    const testing::CliRun r =
        testing::runCli("validate " + testing::shellWord(scenesDir.string()) + " --test " +
                        testing::shellWord(dir.string()) + " --out " +
                        testing::shellWord(out.string()) + " -q --jobs 2");
    EXPECT_EQ(r.status, 0) << r.out;

    std::ifstream in(out / "report.json");
    const nlohmann::json report = nlohmann::json::parse(in);
    std::size_t stencilRows = 0, breakageRows = 0;
    for (const nlohmann::json& row : report["rows"]) {
        const std::string variant = row["variant"];
        EXPECT_EQ(row["status"], "pass") << row["scene"] << " " << variant << ": "
                                         << row["message"].dump() << " " << row["reason"].dump();
        ++(variant == "stencil" ? stencilRows : breakageRows);
    }
    // Every scene has its stencil row (one per expectation set), and the breakages are there.
    EXPECT_GE(stencilRows, files.size());
    EXPECT_GE(breakageRows, 15u);
}

}  // namespace
}  // namespace stencilref
