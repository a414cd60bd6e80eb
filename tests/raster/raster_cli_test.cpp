// `stencilref raster` as a user meets it: the variant's name.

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

}  // namespace
