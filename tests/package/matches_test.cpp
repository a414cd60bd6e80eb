// stencilref::stencilref::testing::matches() from an installed stencilref: the stencil image of a
// bundled scene matches its reference; with the mirror's stencil mask off it does not, and the
// failure names the class that scene's expect block predicts (mirror_leak).

#include <cstdio>
#include <string>

#include <gtest/gtest-spi.h>
#include <gtest/gtest.h>

#include "raster/raster.h"
#include "raytrace/raytrace.h"
#include "scenes/scenes.h"
#include "testing/testing.h"

TEST(InstalledStencilref, MatchesPassesTheStencilImageAndNamesTheClassOfTheFailingOne) {
    // Not `using namespace stencilref`: its testing would be ambiguous with GoogleTest's.
    using stencilref::Image;
    namespace raster = stencilref::raster;
    namespace raytrace = stencilref::raytrace;
    namespace scenes = stencilref::scenes;
    const scenes::Scene scene = scenes::loadScene(STENCILREF_SCENE);
    raytrace::TraceConfig traceConfig;
    traceConfig.maxDepth = 1;
    traceConfig.layers = true;
    traceConfig.virtualImages = true;
    const Image reference = raytrace::trace(scene, traceConfig);
    raster::Rasterizer rasterizer(scene);

    EXPECT_TRUE(stencilref::testing::matches(reference, rasterizer.render({})));

    raster::RasterConfig unmasked;
    unmasked.protections.mirrorStencil = false;
    const Image leaking = rasterizer.render(unmasked);
    const ::testing::AssertionResult result = stencilref::testing::matches(reference, leaking);
    EXPECT_FALSE(result);
    std::printf("the failure's message:\n%s", result.message());
    EXPECT_NE(std::string(result.message()).find("mirror_leak: "), std::string::npos)
        << result.message();
    EXPECT_NONFATAL_FAILURE(EXPECT_TRUE(stencilref::testing::matches(reference, leaking)),
                            "mirror_leak: ");
}
