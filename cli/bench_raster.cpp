// `stencilref bench raster`: milliseconds per pass and per frame of the stencil and naive variants
// and of one plain scene pass, on the heavy bench scene, in one process and one GL context.

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/bench_scene.h"
#include "cli/commands.h"
#include "raster/bench.h"
#include "raster/raster.h"

namespace stencilref::cli {
namespace {

/// The settings of `bench raster`.
struct BenchRasterOptions {
    int teapot = 125;  ///< teapot subdivisions per patch side
    int repeat = 5;    ///< timed frames per series
    int threads = 0;   ///< llvmpipe threads, 0 = one per core
    std::string json;  ///< where to write the figures as JSON; empty: nowhere
};

/// One configuration and its times over the repetitions.
struct Series {
    std::string name;
    raster::RasterConfig config;
    raster::BenchOptions options;
    std::vector<std::string> passOrder;
    std::map<std::string, std::vector<double>> passes;
    std::vector<double> frames;   ///< sum of the passes (draw work, read-back excluded)
    std::vector<double> renders;  ///< the whole render() call, read-back of every AOV included
};

/// The plain scene pass alone (the baseline), the stencil variant, the naive variant.
std::vector<Series> makeSeries() {
    std::vector<Series> series(3);
    series[0].name = "plain";
    series[0].options.scenePassOnly = true;
    series[1].name = raster::kStencilVariant;
    series[2].name = raster::kNaiveVariant;
    series[2].config.protections = raster::Protections::naive();
    return series;
}

/// Renders one timed frame of `s`, and records its times when `record` (not for warm-ups).
void timeFrame(raster::BenchRasterizer& rasterizer, Series& s, bool record) {
    const auto start = std::chrono::steady_clock::now();
    // The image is dropped inside the timed interval, as a caller of render() would drop it.
    const std::vector<raster::PassTiming> passes =
        std::move(rasterizer.render(s.config, s.options).passes);
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    if (!record) return;
    double frame = 0.0;
    for (const raster::PassTiming& t : passes) {
        if (!s.passes.count(t.name)) s.passOrder.push_back(t.name);
        s.passes[t.name].push_back(t.ms);
        frame += t.ms;
    }
    s.frames.push_back(frame);
    s.renders.push_back(ms);
}

int runBenchRaster(const BenchRasterOptions& o) {
    const scenes::Scene scene = makeBenchScene(o.teapot);
    raster::BenchRasterizer rasterizer(scene, o.threads);
    std::vector<Series> series = makeSeries();
    for (Series& s : series) s.config.threads = o.threads;

    const bool progress = stderrIsTerminal();
    // One warm-up frame of each (shader compilation, first-touch allocations), then the timed
    // frames, interleaved so that drift hits every series alike.
    for (int rep = -1; rep < o.repeat; ++rep)
        for (Series& s : series) {
            if (progress)
                fmt::print(stderr, "\rbench raster: {} frame {}/{}   ", s.name, rep + 1, o.repeat);
            timeFrame(rasterizer, s, rep >= 0);
        }
    if (progress) fmt::print(stderr, "\r{:60}\r", "");

    // The text goes to stdout unless the JSON does.
    const bool text = o.json != "-";
    if (text)
        fmt::print("bench raster: teapot {} ({} triangles), {}x{}, {}, {} frames each, medians\n",
                   o.teapot, scene.triangleCount(), scene.camera.width, scene.camera.height,
                   rasterizer.glInfo().renderer, o.repeat);
    nlohmann::json j;
    j["teapot"] = o.teapot;
    j["triangles"] = scene.triangleCount();
    j["width"] = scene.camera.width;
    j["height"] = scene.camera.height;
    j["glRenderer"] = rasterizer.glInfo().renderer;
    j["repeat"] = o.repeat;
    j["series"] = nlohmann::json::object();
    for (const Series& s : series) {
        nlohmann::json passes = nlohmann::json::array();
        for (const std::string& name : s.passOrder) {
            const double ms = median(s.passes.at(name));
            if (text) fmt::print("  {:<8} pass  {:<16} {:9.1f} ms\n", s.name, name, ms);
            passes.push_back({{"name", name}, {"ms", ms}});
        }
        if (text)
            fmt::print("  {:<8} frame {:<16} {:9.1f} ms   (render() with read-back {:.1f} ms)\n",
                       s.name, "", median(s.frames), median(s.renders));
        j["series"][s.name] = {
            {"passes", passes}, {"frameMs", median(s.frames)}, {"renderMs", median(s.renders)}};
    }
    const double ratio = median(series[1].frames) / median(series[2].frames);
    j["stencilOverNaive"] = ratio;
    if (!o.json.empty()) writeTextOutput(o.json, j.dump(2) + "\n");
    if (text) fmt::print("stencil/naive frame time: {:.3f} (goal <= 1.2)\n", ratio);
    return 0;
}

}  // namespace

Command addBenchRasterCommand(CLI::App& bench) {
    auto o = std::make_shared<BenchRasterOptions>();
    CLI::App* sub = bench.add_subcommand(
        "raster",
        "Time the rasterizer's passes on the bench scene (teapot on a receiver, mirror "
        "behind it, 1920x1080): stencil vs naive vs one plain scene pass");
    sub->add_option("--teapot", o->teapot,
                    "Teapot subdivisions per patch side (125 = about 1M triangles)")
        ->check(integerIn(1, 400))
        ->capture_default_str();
    sub->add_option("--repeat", o->repeat, "Timed frames per configuration (medians are printed)")
        ->check(integerIn(1, 100))
        ->capture_default_str();
    addThreadsOption(*sub, o->threads, "llvmpipe threads (LP_NUM_THREADS)");
    sub->add_option("--json", o->json,
                    "Also write the figures as JSON to FILE ('-' = stdout; default: none)")
        ->type_name("FILE");
    return {sub, [o] { return runBenchRaster(*o); }};
}

}  // namespace stencilref::cli
