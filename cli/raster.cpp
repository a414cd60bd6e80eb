// `stencilref raster SCENE.json -o OUT.exr`: the stencil rasterizer (raster/raster.h).

#include <chrono>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/json.h"
#include "cli/outputs.h"
#include "core/error.h"
#include "core/image.h"
#include "raster/raster.h"
#include "scenes/limits.h"
#include "scenes/scenes.h"

namespace stencilref::cli {
namespace {

/// `raster --json`: the settings of the frame, what rendered it and its times.
struct RasterResult {
    std::string scene;                 ///< the scene file as given
    std::string output;                ///< the image written
    std::optional<std::string> png;    ///< the PNG also written, or null
    int width = 0;                     ///< pixels
    int height = 0;                    ///< pixels
    std::string variant;               ///< raster::variantName of the protections
    std::vector<std::string> toggles;  ///< the protections turned off ("no-clip-plane", ...)
    int spp = 0;
    double ms = 0.0;  ///< milliseconds, from the context's creation to the read-back's end
    std::string glRenderer;
    std::string glVersion;
    std::map<std::string, std::string> metadata;  ///< the image's metadata (docs/aov.md)
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(RasterResult, scene, output, png, width, height, variant,
                                   toggles, spp, ms, glRenderer, glVersion, metadata)

}  // namespace

CLI::App* addRasterCommand(CLI::App& app, RasterOptions& options) {
    CLI::App* sub = app.add_subcommand(
        "raster",
        "Rasterize a scene with the stencil technique on OSMesa (OpenGL 3.3 core; llvmpipe, or\n"
        "softpipe with GALLIUM_DRIVER=softpipe): colour plus the AOVs of docs/aov.md");
    sub->add_option("scene", options.scene, "Scene file (JSON, see scenes/README.md)")
        ->required()
        ->check(CLI::ExistingFile);
    sub->add_option("-o,--output", options.output,
                    "Output image: .exr keeps every AOV and the metadata, .png colour only (sRGB)")
        ->required()
        ->type_name("FILE")
        ->check(extensionIn({".exr", ".png"}, "EXR or PNG"));
    sub->add_option("--png", options.png,
                    "Also write an sRGB PNG of the colour to FILE (default: none)")
        ->type_name("FILE")
        ->check(extensionIn({".png"}, "PNG"));
    sub->add_option("--variant", options.variant,
                    "stencil: the technique complete; naive: the three stencil protections off\n"
                    "(mirror mask, accept-once shadow, receiver confinement), the rest kept")
        ->check(CLI::IsMember({"stencil", "naive"}))
        ->capture_default_str();
    const auto protections = raster::protectionTable();
    STENCILREF_CHECK_EQ(protections.size(), options.off.size());
    for (std::size_t k = 0; k < protections.size(); ++k)
        sub->add_flag(std::string("--") + protections[k].toggle, options.off[k],
                      std::string(protections[k].withoutIt) + " (default: off)");
    sub->add_option("--spp", options.spp,
                    "Samples per pixel (the same sub-pixel offsets as `trace`, averaged; AOVs from "
                    "the centre sample)")
        ->check(integerIn(1, scenes::kMaxSpp))
        ->capture_default_str();
    sub->add_option("--subpixel-bits", options.subpixelBits,
                    "Emulate a rasterizer with N sub-pixel bits: vertex positions snapped to\n"
                    "1/2^N pixel (GL requires N >= 4; 0: llvmpipe's own 8 bits)")
        ->check(integerIn(0, raster::kMaxSubpixelBits))
        ->capture_default_str();
    addThreadsOption(*sub, options.threads,
                     "llvmpipe threads (sets LP_NUM_THREADS before the context)");
    addMemoryLimitOption(*sub, options.memoryLimit);
    sub->add_option("--json", options.json,
                    "Also write the result as JSON to FILE ('-' = stdout, then no summary line; "
                    "default: none)")
        ->type_name("FILE");
    sub->add_option("--dump-passes", options.dumpPasses,
                    "Write the colour and the stencil (R = accept-once bit, G = receiver id / 15,\n"
                    "B = mirror id / 7) as PNGs to DIR after every pass (default: none)")
        ->type_name("DIR");
    return sub;
}

int runRaster(const RasterOptions& options) {
    const auto protections = raster::protectionTable();
    raster::RasterConfig config;
    config.protections =
        options.variant == "naive" ? raster::Protections::naive() : raster::Protections{};
    for (std::size_t k = 0; k < options.off.size(); ++k)
        if (options.off[k]) config.protections.*(protections[k].flag) = false;
    config.spp = options.spp;
    config.subpixelBits = options.subpixelBits;
    config.threads = options.threads;
    config.dumpPassesDir = options.dumpPasses;

    // Every output is checked before the work, and written only when all of it is ready.
    RunOutputs outputs;
    outputs.protect(options.scene);
    outputs.addImage(options.output);
    outputs.addImage(options.png);
    outputs.addText(options.json);
    const scenes::Scene scene = scenes::loadScene(options.scene, {options.memoryLimit});
    outputs.protect(scene.files);
    const auto start = std::chrono::steady_clock::now();
    raster::Rasterizer rasterizer(scene, config.threads, options.memoryLimit);
    const Image image = rasterizer.render(config);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    outputs.stageImage(image, options.output);
    outputs.stageImage(image, options.png);
    if (!options.json.empty()) {
        RasterResult r;
        r.scene = options.scene;
        r.output = options.output;
        if (!options.png.empty()) r.png = options.png;
        r.width = image.width();
        r.height = image.height();
        r.variant = raster::variantName(config.protections);
        r.toggles = config.protections.disabledNames();
        r.spp = config.spp;
        r.ms = ms;
        r.glRenderer = rasterizer.glInfo().renderer;
        r.glVersion = rasterizer.glInfo().version;
        r.metadata = image.metadata();
        outputs.stageText(options.json, nlohmann::json(r).dump(2) + "\n");
    }
    outputs.commit();

    if (options.json != "-")
        fmt::print("raster: {} -> {} ({}x{}, {}, spp {}, {:.0f} ms, {})\n", options.scene,
                   options.output, image.width(), image.height(),
                   raster::variantName(config.protections), config.spp, ms,
                   rasterizer.glInfo().renderer);
    return 0;
}

}  // namespace stencilref::cli
