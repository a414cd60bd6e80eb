// `stencilref raster` and `stencilref bench raster` as a user meets them: the variant's name,
// the limits of the flags, the bench's JSON.

#include <cctype>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/run_cli.h"

namespace {

using stencilref::testing::CliRun;
using stencilref::testing::runCli;

const std::string kDemo = "'" + std::string(STENCILREF_SOURCE_DIR) + "/scenes/demo.json'";

std::string scratch(const std::string& name) {
    return "'" + stencilref::testing::scratchPath("raster_cli_test", name).string() + "'";
}

nlohmann::json rasterJson(const std::string& flags) {
    const CliRun r = runCli("raster " + kDemo + " -o " + scratch("out.exr") + " --json - " + flags);
    EXPECT_EQ(r.status, 0) << r.out;
    return r.status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json();
}

TEST(RasterCli, TheVariantIsNamedAfterTheProtectionsOff) {
    const nlohmann::json stencil = rasterJson("");
    EXPECT_EQ(stencil["variant"], "stencil");
    EXPECT_EQ(stencil["metadata"]["variant"], "stencil");
    const nlohmann::json naive = rasterJson("--variant naive");
    EXPECT_EQ(naive["variant"], "naive");
    EXPECT_EQ(naive["metadata"]["toggles"],
              "no-mirror-stencil,no-shadow-stencil,no-receiver-stencil");
    const nlohmann::json one = rasterJson("--no-cull-flip");
    EXPECT_EQ(one["variant"], "no-cull-flip");
    EXPECT_EQ(one["metadata"]["variant"], "no-cull-flip");
    const nlohmann::json more = rasterJson("--variant naive --no-clip-plane");
    EXPECT_EQ(more["metadata"]["variant"],
              "no-mirror-stencil,no-clip-plane,no-shadow-stencil,no-receiver-stencil");
}

TEST(RasterCli, SamplesPerPixelOutsideOneTo4096AreAUsageError) {
    for (const char* spp : {"0", "4097"}) {
        const CliRun r = runCli("raster " + kDemo + " -o " + scratch("spp.exr") + " --spp " + spp);
        EXPECT_EQ(r.status, 2) << r.out;
        EXPECT_NE(r.out.find("--spp"), std::string::npos) << r.out;
    }
}

/// Every key of `j`, at any depth, starts with a lower-case letter and has no '.', '-' or '_'.
void expectCamelCaseKeys(const nlohmann::json& j, const std::string& where) {
    if (j.is_array())
        for (const nlohmann::json& e : j) expectCamelCaseKeys(e, where + "[]");
    if (!j.is_object()) return;
    for (const auto& [key, value] : j.items()) {
        ASSERT_FALSE(key.empty()) << where;
        EXPECT_TRUE(std::islower(static_cast<unsigned char>(key[0]))) << where << "/" << key;
        EXPECT_EQ(key.find_first_of(".-_ "), std::string::npos) << where << "/" << key;
        expectCamelCaseKeys(value, where + "/" + key);
    }
}

TEST(BenchRasterCli, JsonHasCamelCaseKeysAndEachSeriesPasses) {
    const CliRun r = runCli("bench raster --teapot 2 --repeat 1 --json -");
    ASSERT_EQ(r.status, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);  // nothing but the JSON on stdout
    expectCamelCaseKeys(j, "");
    EXPECT_EQ(j["teapot"], 2);
    EXPECT_EQ(j["width"], 1920);
    EXPECT_EQ(j["repeat"], 1);
    ASSERT_EQ(j["series"]["plain"]["passes"].size(), 1u);
    EXPECT_EQ(j["series"]["plain"]["passes"][0]["name"], "scene");
    // The bench scene: a receiver and one mirror behind the teapot.
    const nlohmann::json& stencil = j["series"]["stencil"]["passes"];
    ASSERT_EQ(stencil.size(), 7u);
    EXPECT_EQ(stencil[2]["name"], "mirror1.mark");
    EXPECT_EQ(stencil[6]["name"], "mirror1.term");
    // Naive keeps the depth reset: the same passes.
    EXPECT_EQ(j["series"]["naive"]["passes"].size(), 7u);
    double sum = 0.0;
    for (const nlohmann::json& p : stencil) sum += p["ms"].get<double>();
    EXPECT_NEAR(j["series"]["stencil"]["frameMs"].get<double>(), sum, 1e-9 * (1.0 + sum));
    EXPECT_GE(j["series"]["stencil"]["renderMs"].get<double>(), 0.0);
    EXPECT_GT(j["stencilOverNaive"].get<double>(), 0.0);
}

}  // namespace
