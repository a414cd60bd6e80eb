// `stencilref trace SCENE.json -o OUT.exr`: the Embree ground truth of a scene, with its AOVs.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/json.h"
#include "cli/outputs.h"
#include "cli/progress.h"
#include "core/image.h"
#include "raytrace/raytrace.h"
#include "scenes/limits.h"
#include "scenes/scenes.h"

namespace stencilref::cli {
namespace {

/// Rays traced, by kind, and their sum.
struct RayFigures {
    std::uint64_t primary = 0;
    std::uint64_t shadow = 0;
    std::uint64_t reflection = 0;
    std::uint64_t virtualRays = 0;  ///< the key `virtual`
    std::uint64_t total = 0;
};

// By hand, as the key `virtual` cannot be a member's name.
void to_json(nlohmann::json& j, const RayFigures& r) {
    j = {{"primary", r.primary},
         {"shadow", r.shadow},
         {"reflection", r.reflection},
         {"virtual", r.virtualRays},
         {"total", r.total}};
}

/// `trace --json`: the settings of the render and its figures.
struct TraceResult {
    std::string scene;               ///< the scene file as given
    std::string output;              ///< the image written
    std::optional<std::string> png;  ///< the PNG also written, or null
    int width = 0;                   ///< pixels
    int height = 0;                  ///< pixels
    int spp = 0;
    int maxDepth = 0;
    bool layers = false;
    bool virtualImages = false;  ///< the key `virtual`
    int threads = 0;             ///< worker threads used
    RayFigures rays;
    double buildSeconds = 0.0;    ///< building the Embree scene
    double renderSeconds = 0.0;   ///< the render, build excluded
    double mraysPerSecond = 0.0;  ///< rays.total over renderSeconds, in millions
    std::size_t embreeBytes = 0;  ///< memory Embree holds
    std::string embreeVersion;
};

// By hand, as the key `virtual` cannot be a member's name.
void to_json(nlohmann::json& j, const TraceResult& t) {
    j = {{"scene", t.scene},
         {"output", t.output},
         {"png", t.png},
         {"width", t.width},
         {"height", t.height},
         {"spp", t.spp},
         {"maxDepth", t.maxDepth},
         {"layers", t.layers},
         {"virtual", t.virtualImages},
         {"threads", t.threads},
         {"rays", t.rays},
         {"buildSeconds", t.buildSeconds},
         {"renderSeconds", t.renderSeconds},
         {"mraysPerSecond", t.mraysPerSecond},
         {"embreeBytes", t.embreeBytes},
         {"embreeVersion", t.embreeVersion}};
}

TraceResult summarizeTrace(const TraceOptions& options, const raytrace::TraceConfig& config,
                           const raytrace::TraceStats& stats) {
    TraceResult t;
    t.scene = options.scene;
    t.output = options.output;
    if (!options.png.empty()) t.png = options.png;
    t.width = stats.width;
    t.height = stats.height;
    t.spp = config.spp;
    t.maxDepth = config.maxDepth;
    t.layers = config.layers;
    t.virtualImages = config.virtualImages;
    t.threads = stats.threads;
    t.rays = {stats.rays.primary, stats.rays.shadow, stats.rays.reflection, stats.rays.virtualRays,
              stats.rays.total()};
    t.buildSeconds = stats.buildSeconds;
    t.renderSeconds = stats.renderSeconds;
    t.mraysPerSecond = stats.mraysPerSecond();
    t.embreeBytes = stats.embreeBytes;
    t.embreeVersion = raytrace::embreeVersion();
    return t;
}

}  // namespace

CLI::App* addTraceCommand(CLI::App& app, TraceOptions& options) {
    CLI::App* sub = app.add_subcommand(
        "trace", "Ray trace a scene with Embree: the ground truth, with its AOVs (docs/aov.md)");
    sub->add_option("scene", options.scene, "Scene file (JSON, see scenes/README.md)")
        ->required()
        ->check(CLI::ExistingFile);
    sub->add_option(
           "-o,--output", options.output,
           "Output image: .exr keeps every AOV channel and the metadata, .png is sRGB colour")
        ->required()
        ->type_name("FILE")
        ->check(extensionIn({".exr", ".png"}, "EXR or PNG"));
    sub->add_option("--png", options.png,
                    "Also write an sRGB PNG of the colour to FILE (default: none)")
        ->type_name("FILE")
        ->check(extensionIn({".png"}, "PNG"));
    sub->add_option("--spp", options.config.spp,
                    "Samples per pixel (the offsets both renderers share; AOVs from the centre)")
        ->capture_default_str()
        ->check(integerIn(1, scenes::kMaxSpp));
    sub->add_option("--max-depth", options.config.maxDepth,
                    "Mirror reflections per path; when spent a mirror shows its shaded surface")
        ->capture_default_str()
        ->check(integerIn(0, scenes::kMaxMirrorDepth));
    addThreadsOption(*sub, options.config.threads, "Worker threads");
    addMemoryLimitOption(*sub, options.config.memoryLimit);
    sub->add_flag("--layers", options.config.layers,
                  "Add the shadowLayers channel: distinct caster surfaces towards the shadow light "
                  "(without it the channel is absent; default: off)");
    sub->add_flag("--virtual", options.config.virtualImages,
                  "Add virtual<id>.R/G/B per mirror: its reflection over the whole frame, unmasked "
                  "(default: off)");
    sub->add_flag("-q,--quiet", options.quiet, "No summary line (default: off)");
    sub->add_option("--json", options.json,
                    "Also write the figures as JSON to FILE ('-' = stdout, then no summary line; "
                    "default: none)")
        ->type_name("FILE");
    return sub;
}

int runTrace(const TraceOptions& options) {
    // Every output is checked before the work, and written only when all of it is ready.
    RunOutputs outputs;
    outputs.protect(options.scene);
    outputs.addImage(options.output);
    outputs.addImage(options.png);
    outputs.addText(options.json);
    const scenes::Scene scene = scenes::loadScene(options.scene, {options.config.memoryLimit});
    outputs.protect(scene.files);
    raytrace::TraceConfig config = options.config;
    ProgressBar bar("trace");
    config.progress = [&bar](float fraction) { bar.update(fraction); };
    raytrace::TraceStats stats;
    const Image image = raytrace::trace(scene, config, &stats);
    bar.finish();
    outputs.stageImage(image, options.output);
    outputs.stageImage(image, options.png);
    if (!options.json.empty())
        outputs.stageText(options.json,
                          jsonText(nlohmann::json(summarizeTrace(options, config, stats))));
    outputs.commit();

    const double mrays = double(stats.rays.total()) * 1e-6;
    if (options.json != "-" && !options.quiet)
        fmt::print(
            "trace: {}x{}, spp {}, {:.3f} Mrays ({:.3f} primary, {:.3f} shadow, "
            "{:.3f} reflection, {:.3f} virtual) in {:.3f} s ({:.1f} Mrays/s, "
            "{} threads, build {:.3f} s) -> {}\n",
            stats.width, stats.height, config.spp, mrays, double(stats.rays.primary) * 1e-6,
            double(stats.rays.shadow) * 1e-6, double(stats.rays.reflection) * 1e-6,
            double(stats.rays.virtualRays) * 1e-6, stats.renderSeconds, stats.mraysPerSecond(),
            stats.threads, stats.buildSeconds, options.output);
    return 0;
}

}  // namespace stencilref::cli
