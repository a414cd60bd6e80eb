// `stencilref trace SCENE.json -o OUT.exr`: the Embree ground truth of a scene, with its AOVs.

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <memory>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/progress.h"
#include "core/image.h"
#include "raytrace/raytrace.h"
#include "scenes/limits.h"
#include "scenes/scenes.h"

namespace stencilref::cli {

Command addTraceCommand(CLI::App& app) {
    struct Options {
        std::string scene;
        std::string output;
        std::string png;
        std::string json;
        raytrace::TraceConfig config;
    };
    auto options = std::make_shared<Options>();
    CLI::App* sub = app.add_subcommand(
        "trace", "Ray trace a scene with Embree: the ground truth, with its AOVs (docs/aov.md)");
    sub->add_option("scene", options->scene, "Scene file (JSON, see scenes/README.md)")
        ->required()
        ->check(CLI::ExistingFile);
    sub->add_option(
           "-o,--output", options->output,
           "Output image: .exr keeps every AOV channel and the metadata, .png is sRGB colour")
        ->required()
        ->type_name("FILE")
        ->check(extensionIn({".exr", ".png"}, "EXR or PNG"));
    sub->add_option("--png", options->png, "Also write an sRGB PNG of the colour to FILE")
        ->type_name("FILE")
        ->check(extensionIn({".png"}, "PNG"));
    sub->add_option("--spp", options->config.spp,
                    "Samples per pixel (the offsets both renderers share; AOVs from the centre)")
        ->capture_default_str()
        ->check(CLI::Range(1, scenes::kMaxSpp));
    sub->add_option("--max-depth", options->config.maxDepth,
                    "Mirror reflections per path; when spent a mirror shows its shaded surface")
        ->capture_default_str()
        ->check(CLI::Range(0, scenes::kMaxMirrorDepth));
    sub->add_option("--threads", options->config.threads, "Worker threads (0 = all cores)")
        ->capture_default_str()
        ->check(CLI::NonNegativeNumber);
    sub->add_flag("--layers", options->config.layers,
                  "Add the shadowLayers channel: distinct caster surfaces towards the shadow light "
                  "(without it the channel is absent)");
    sub->add_flag(
        "--virtual", options->config.virtualImages,
        "Add virtual<id>.R/G/B per mirror: its reflection over the whole frame, unmasked");
    sub->add_option("--json", options->json,
                    "Also write the figures as JSON to FILE ('-' = stdout, then no summary line)")
        ->type_name("FILE");

    return {sub, [options] {
                const scenes::Scene scene = scenes::loadScene(options->scene);
                raytrace::TraceConfig config = options->config;
                ProgressBar bar("trace");
                config.progress = [&bar](float fraction) { bar.update(fraction); };
                raytrace::TraceStats stats;
                const Image image = raytrace::trace(scene, config, &stats);
                bar.finish();
                writeImage(image, options->output);
                if (!options->png.empty()) writeImage(image, options->png);

                const double mrays = double(stats.rays.total()) * 1e-6;
                if (options->json != "-")
                    fmt::print(
                        "trace: {}x{}, spp {}, {:.3f} Mrays ({:.3f} primary, {:.3f} shadow, "
                        "{:.3f} reflection, {:.3f} virtual) in {:.3f} s ({:.1f} Mrays/s, "
                        "{} threads, build {:.3f} s) -> {}\n",
                        stats.width, stats.height, config.spp, mrays,
                        double(stats.rays.primary) * 1e-6, double(stats.rays.shadow) * 1e-6,
                        double(stats.rays.reflection) * 1e-6, double(stats.rays.virtualRays) * 1e-6,
                        stats.renderSeconds, stats.mraysPerSecond(), stats.threads,
                        stats.buildSeconds, options->output);
                if (!options->json.empty()) {
                    nlohmann::json j = {
                        {"scene", options->scene},
                        {"output", options->output},
                        {"png", options->png.empty() ? nlohmann::json(nullptr)
                                                     : nlohmann::json(options->png)},
                        {"width", stats.width},
                        {"height", stats.height},
                        {"spp", config.spp},
                        {"max_depth", config.maxDepth},
                        {"layers", config.layers},
                        {"virtual", config.virtualImages},
                        {"threads", stats.threads},
                        {"rays",
                         {{"primary", stats.rays.primary},
                          {"shadow", stats.rays.shadow},
                          {"reflection", stats.rays.reflection},
                          {"virtual", stats.rays.virtualRays},
                          {"total", stats.rays.total()}}},
                        {"build_seconds", stats.buildSeconds},
                        {"render_seconds", stats.renderSeconds},
                        {"mrays_per_second", stats.mraysPerSecond()},
                        {"embree_bytes", stats.embreeBytes},
                        {"embree_version", raytrace::embreeVersion()},
                    };
                    writeTextOutput(options->json, j.dump(2) + "\n");
                }
                return 0;
            }};
}

}  // namespace stencilref::cli
