// The C++ API in one page: render a scene with the stencil rasterizer and the ray-traced ground
// truth, then compare them: the pixels that differ, the artifact class of each, and the verdict.
// The exit code is the verdict's, as `stencilref compare` gives it.
//
//   render_both SCENE.json [OUT_PREFIX]     e.g. render_both scenes/demo.json out/demo

#include <cstdio>
#include <string>

#include "compare/compare.h"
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
    int exitCode = 0;
    try {
        // 1. Parse and validate. A Scene is world-space triangles plus camera, lights and
        //    materials; both renderers read only this.
        const scenes::Scene scene = scenes::loadScene(argv[1]);

        // 2. The ground truth. One mirror level, because a stencil rasterizer draws one: this
        //    is exactly what a correct rasterizer should produce. The shadow layers and the
        //    mirrors' virtual images are the AOVs that let compare name each artifact.
        raytrace::TraceConfig traceConfig;
        traceConfig.maxDepth = 1;
        traceConfig.layers = true;
        traceConfig.virtualImages = true;
        const Image reference = raytrace::trace(scene, traceConfig);

        // 3. The technique under test, every protection on; Protections::naive() would show
        //    its artifacts instead.
        raster::RasterConfig rasterConfig;
        rasterConfig.protections = raster::Protections{};
        const Image test = raster::rasterize(scene, rasterConfig);

        // 4. Compare with the documented defaults: the colour in sRGB, as a viewer would see
        //    it, a pixel failing when a channel is off by more than 3/255; the reference's AOVs
        //    give each failing pixel its artifact class, and the classes decide the verdict.
        const compare::CompareConfig compareConfig;
        const compare::CompareResult result = compare::compare(reference, test, compareConfig);
        std::printf("%s: %zu of %zu pixels differ by more than %g/255\n", argv[1],
                    result.metrics.pixelsOverFail, result.metrics.pixels,
                    compareConfig.failThreshold);
        for (const compare::ClassResult& c : result.diagnosis.classes)
            if (c.pixels) std::printf("  %s: %zu pixels\n", compare::className(c.cls), c.pixels);
        std::printf("%s: %s\n", compare::statusName(result.status), result.reason.c_str());
        exitCode = result.exitCode();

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
    return exitCode;
}
