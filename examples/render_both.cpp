// The C++ API in one page: render a scene with the stencil rasterizer and the ray-traced ground
// truth, then count the pixels where they differ. (The compare/ module, when it lands, replaces
// the hand-written loop at the end with compare() and its diagnosis.)
//
//   render_both SCENE.json [OUT_PREFIX]     e.g. render_both scenes/demo.json out/demo

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/error.h"
#include "core/image.h"
#include "raster/raster.h"
#include "raytrace/raytrace.h"
#include "scenes/scenes.h"

using namespace stencilref;

int main(int argc, char** argv) {
    if (argc < 2 || argc > 3) {
        std::fprintf(stderr, "usage: render_both SCENE.json [OUT_PREFIX]\n");
        return 2;
    }
    try {
        // 1. Parse and validate. A Scene is world-space triangles plus camera, lights and
        //    materials; both renderers read only this.
        const scenes::Scene scene = scenes::loadScene(argv[1]);

        // 2. The ground truth. One mirror level, because a stencil rasterizer draws one: this
        //    is exactly what a correct rasterizer should produce.
        raytrace::TraceConfig traceConfig;
        traceConfig.maxDepth = 1;
        const Image reference = raytrace::trace(scene, traceConfig);

        // 3. The technique under test, every protection on; Protections::naive() would show
        //    its artifacts instead.
        raster::RasterConfig rasterConfig;
        rasterConfig.protections = raster::Protections{};
        const Image test = raster::rasterize(scene, rasterConfig);

        // 4. Compare the colour in sRGB, as a viewer would see it: a pixel differs when any
        //    channel is off by more than 3/255.
        std::size_t differing = 0;
        for (int y = 0; y < test.height(); ++y)
            for (int x = 0; x < test.width(); ++x) {
                float worst = 0.0f;
                for (std::size_t c = 0; c < 3; ++c)
                    worst = std::max(worst, std::abs(linearToSrgb(reference.at(c, x, y)) -
                                                     linearToSrgb(test.at(c, x, y))));
                differing += worst > 3.0f / 255.0f;
            }
        std::printf("%s: %zu of %zu pixels differ by more than 3/255\n", argv[1], differing,
                    test.pixelCount());

        // 5. EXR keeps every AOV channel and the metadata; PNG is the sRGB colour.
        if (argc == 3) {
            const std::string prefix = argv[2];
            writeImage(reference, prefix + ".trace.exr");
            writeImage(test, prefix + ".raster.exr");
        }
    } catch (const Error& e) {
        // Every failure is one Error naming the file and, for scenes, the JSON pointer.
        std::fprintf(stderr, "render_both: error: %s\n", e.what());
        return 2;
    }
    return 0;
}
