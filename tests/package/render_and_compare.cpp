// An installed stencilref used from another project: render a scene with the stencil
// rasterizer and the one-level ray-traced reference, compare them, print the verdict.
//
//   render_and_compare SCENE.json      exit 0 when they agree, 1 when they do not, 2 on error

#include <cstdio>

#include "compare/compare.h"
#include "core/error.h"
#include "raster/raster.h"
#include "raytrace/raytrace.h"
#include "scenes/scenes.h"

int main(int argc, char** argv) {
    using namespace stencilref;
    if (argc != 2) {
        std::fprintf(stderr, "usage: render_and_compare SCENE.json\n");
        return 2;
    }
    try {
        const scenes::Scene scene = scenes::loadScene(argv[1]);
        raytrace::TraceConfig traceConfig;
        traceConfig.maxDepth = 1;  // what a one-level stencil rasterizer draws
        traceConfig.layers = true;
        traceConfig.virtualImages = true;
        const Image reference = raytrace::trace(scene, traceConfig);
        const Image test = raster::rasterize(scene, raster::RasterConfig{});
        const compare::CompareResult result = compare::compare(reference, test, {});
        std::printf("%s: %s: %s\n", argv[1], compare::statusName(result.status),
                    result.reason.c_str());
        return result.exitCode();
    } catch (const Error& e) {
        std::fprintf(stderr, "render_and_compare: error: %s\n", e.what());
        return 2;
    }
}
