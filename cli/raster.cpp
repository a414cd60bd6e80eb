// `stencilref raster SCENE.json -o OUT.exr`: the stencil rasterizer (raster/raster.h).

#include <array>
#include <chrono>
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"
#include "raster/raster.h"
#include "scenes/limits.h"
#include "scenes/scenes.h"

namespace stencilref::cli {
namespace {}  // namespace

Command addRasterCommand(CLI::App& app) {
    struct Options {
        std::string scene;
        std::string output;
        std::string png;
        std::string variant = "stencil";
        std::array<bool, 7> off{};  ///< per row of raster::protectionTable(): its toggle given
        int spp = 1;
        int threads = 0;
        std::string json;
        std::string dumpPasses;
    };
    auto o = std::make_shared<Options>();
    CLI::App* sub = app.add_subcommand(
        "raster",
        "Rasterize a scene with the stencil technique on OSMesa (OpenGL 3.3 core; llvmpipe, or\n"
        "softpipe with GALLIUM_DRIVER=softpipe): colour plus the AOVs of docs/aov.md");
    sub->add_option("scene", o->scene, "Scene file (JSON, see scenes/README.md)")->required();
    sub->add_option("-o,--output", o->output,
                    "Output image: .exr keeps every AOV and the metadata, .png colour only (sRGB)")
        ->required()
        ->type_name("FILE")
        ->check(extensionIn({".exr", ".png"}, "EXR or PNG"));
    sub->add_option("--png", o->png, "Also write an sRGB PNG of the colour to FILE (default: none)")
        ->type_name("FILE")
        ->check(extensionIn({".png"}, "PNG"));
    sub->add_option("--variant", o->variant,
                    "stencil: the technique complete; naive: the three stencil protections off\n"
                    "(mirror mask, accept-once shadow, receiver confinement), the rest kept")
        ->check(CLI::IsMember({"stencil", "naive"}))
        ->capture_default_str();
    const auto protections = raster::protectionTable();
    STENCILREF_CHECK_EQ(protections.size(), o->off.size());
    for (std::size_t k = 0; k < protections.size(); ++k)
        sub->add_flag(std::string("--") + protections[k].toggle, o->off[k],
                      std::string(protections[k].withoutIt) + " (default: off)");
    sub->add_option("--spp", o->spp,
                    "Samples per pixel (the same sub-pixel offsets as `trace`, averaged; AOVs from "
                    "the centre sample)")
        ->check(CLI::Range(1, scenes::kMaxSpp))
        ->capture_default_str();
    sub->add_option("--threads", o->threads,
                    "llvmpipe threads (sets LP_NUM_THREADS before the context); 0 = one per core")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    sub->add_option("--json", o->json,
                    "Also write the result as JSON to FILE ('-' = stdout; default: none)")
        ->type_name("FILE");
    sub->add_option("--dump-passes", o->dumpPasses,
                    "Write the colour and the stencil (R = accept-once bit, G = receiver id / 15,\n"
                    "B = mirror id / 7) as PNGs to DIR after every pass (default: none)")
        ->type_name("DIR");

    return {sub, [o, protections] {
                raster::RasterConfig config;
                config.protections =
                    o->variant == "naive" ? raster::Protections::naive() : raster::Protections{};
                for (std::size_t k = 0; k < o->off.size(); ++k)
                    if (o->off[k]) config.protections.*(protections[k].flag) = false;
                config.spp = o->spp;
                config.threads = o->threads;
                config.dumpPassesDir = o->dumpPasses;

                const scenes::Scene scene = scenes::loadScene(o->scene);
                const auto start = std::chrono::steady_clock::now();
                raster::Rasterizer rasterizer(scene, config.threads);
                const Image image = rasterizer.render(config);
                const double ms = std::chrono::duration<double, std::milli>(
                                      std::chrono::steady_clock::now() - start)
                                      .count();
                writeImage(image, o->output);
                if (!o->png.empty()) writeImage(image, o->png);

                const std::string summary = fmt::format(
                    "raster: {} -> {} ({}x{}, {}, spp {}, {:.0f} ms, {})", o->scene, o->output,
                    image.width(), image.height(), raster::variantName(config.protections),
                    config.spp, ms, rasterizer.glInfo().renderer);
                if (o->json != "-") fmt::print("{}\n", summary);
                if (!o->json.empty()) {
                    nlohmann::json j;
                    j["scene"] = o->scene;
                    j["output"] = o->output;
                    j["png"] = o->png.empty() ? nlohmann::json(nullptr) : nlohmann::json(o->png);
                    j["width"] = image.width();
                    j["height"] = image.height();
                    j["variant"] = raster::variantName(config.protections);
                    j["toggles"] = config.protections.disabledNames();
                    j["spp"] = config.spp;
                    j["ms"] = ms;
                    j["glRenderer"] = rasterizer.glInfo().renderer;
                    j["glVersion"] = rasterizer.glInfo().version;
                    j["metadata"] = image.metadata();
                    writeTextOutput(o->json, j.dump(2) + "\n");
                }
                return 0;
            }};
}

}  // namespace stencilref::cli
