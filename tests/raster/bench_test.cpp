// raster/bench.h: timed frames name every pass in order and draw what Rasterizer draws.

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/aov.h"
#include "core/image.h"
#include "raster/bench.h"
#include "raster/raster.h"
#include "scenes/scenes.h"

namespace stencilref::raster {
namespace {

/// The demo scene (ground receiver, mirror, crate), small.
scenes::Scene smallDemo() {
    scenes::Scene scene =
        scenes::loadScene(std::filesystem::path(STENCILREF_SOURCE_DIR) / "scenes" / "demo.json");
    scene.camera.width = 80;
    scene.camera.height = 60;
    return scene;
}

std::vector<std::string> passNames(const TimedFrame& frame) {
    std::vector<std::string> names;
    for (const PassTiming& t : frame.passes) {
        names.push_back(t.name);
        // Every pass draws and waits for the GPU: its time is more than nothing.
        EXPECT_GT(t.ms, 0.0) << t.name;
    }
    return names;
}

bool samePixels(const Image& a, const Image& b) {
    if (a.channelNames() != b.channelNames() || a.width() != b.width()) return false;
    for (std::size_t c = 0; c < a.channelNames().size(); ++c)
        for (int y = 0; y < a.height(); ++y)
            for (int x = 0; x < a.width(); ++x)
                if (a.at(c, x, y) != b.at(c, x, y)) return false;
    return true;
}

TEST(BenchRasterizer, TimesEveryPassOfTheDemoInOrderAndDrawsWhatRenderDraws) {
    const scenes::Scene scene = smallDemo();
    RasterConfig config;
    config.spp = 2;  // times are summed over the samples: each pass is named once
    BenchRasterizer bench(scene);
    const auto start = std::chrono::steady_clock::now();
    const TimedFrame frame = bench.render(config);
    const double wallMs =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    // The passes run one after the other inside the frame: their times add up to at most the
    // frame's wall time, measured here on another clock reading.
    double passMs = 0.0;
    for (const PassTiming& t : frame.passes) passMs += t.ms;
    EXPECT_LE(passMs, wallMs);
    EXPECT_EQ(passNames(frame),
              (std::vector<std::string>{"scene", "shadow", "mirror1.mark", "mirror1.reset",
                                        "mirror1.reflect", "mirror1.shadow", "mirror1.term"}));
    EXPECT_TRUE(samePixels(frame.image, rasterize(scene, config)));
}

TEST(BenchRasterizer, TheScenePassAloneDrawsNoReflectionAndNoShadow) {
    const scenes::Scene scene = smallDemo();
    BenchOptions options;
    options.scenePassOnly = true;
    const TimedFrame frame = BenchRasterizer(scene).render(RasterConfig{}, options);
    EXPECT_EQ(passNames(frame), std::vector<std::string>{"scene"});
    int mirror = 0, reflected = 0, shadowed = 0;
    for (int y = 0; y < frame.image.height(); ++y)
        for (int x = 0; x < frame.image.width(); ++x) {
            mirror += frame.image.at(*frame.image.findChannel(aov::kMirror), x, y) == 1.0f;
            reflected += frame.image.at(*frame.image.findChannel(aov::kBounces), x, y) != 0.0f;
            shadowed += frame.image.at(*frame.image.findChannel(aov::kShadow), x, y) != 0.0f;
        }
    EXPECT_GT(mirror, 100);  // the mirror is drawn as a surface, nothing in it
    EXPECT_EQ(reflected, 0);
    EXPECT_EQ(shadowed, 0);
}

}  // namespace
}  // namespace stencilref::raster
