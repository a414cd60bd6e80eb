// `stencilref bench raster`: milliseconds per pass and per frame of the stencil and naive variants
// and of one plain scene pass, on the heavy bench scene, in one process and one GL context.

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/bench_scene.h"
#include "cli/commands.h"
#include "raster/raster.h"

namespace stencilref::cli {
namespace {

/// The per-pass and per-frame times of one configuration over the repetitions.
struct Series {
    std::string name;
    raster::RasterConfig config;
    std::vector<std::string> passOrder;
    std::map<std::string, std::vector<double>> passes;
    std::vector<double> frames;   ///< sum of the passes (draw work, read-back excluded)
    std::vector<double> renders;  ///< the whole render() call, read-back of every AOV included
};

}  // namespace

Command addBenchRasterCommand(CLI::App& bench) {
    struct Options {
        int teapot = 125;
        int repeat = 5;
        int threads = 0;
        std::string json;
    };
    auto o = std::make_shared<Options>();
    CLI::App* sub = bench.add_subcommand(
        "raster",
        "Time the rasterizer's passes on the bench scene (teapot on a receiver, mirror "
        "behind it, 1920x1080): stencil vs naive vs one plain scene pass");
    sub->add_option("--teapot", o->teapot,
                    "Teapot subdivisions per patch side (125 = about 1M triangles)")
        ->check(CLI::Range(1, 400))
        ->capture_default_str();
    sub->add_option("--repeat", o->repeat, "Timed frames per configuration (medians are printed)")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    sub->add_option("--threads", o->threads, "llvmpipe threads (LP_NUM_THREADS); 0 = one per core")
        ->check(CLI::Range(0, 1024))
        ->capture_default_str();
    sub->add_option("--json", o->json,
                    "Also write the figures as JSON to FILE ('-' = stdout; default: none)")
        ->type_name("FILE");

    return {sub, [o] {
                const scenes::Scene scene = makeBenchScene(o->teapot);
                raster::Rasterizer rasterizer(scene, o->threads);

                std::vector<Series> series(3);
                series[0].name = "plain";
                series[0].config.scenePassOnly = true;
                series[1].name = "stencil";
                series[1].config.variant = raster::Variant::Stencil;
                series[2].name = "naive";
                series[2].config.variant = raster::Variant::Naive;
                for (Series& s : series) {
                    s.config.protections = raster::Protections::forVariant(s.config.variant);
                    s.config.measurePasses = true;
                    s.config.threads = o->threads;
                }
                const bool progress = stderrIsTerminal();
                // One warm-up frame of each (shader compilation, first-touch allocations), then
                // the timed frames, interleaved so that drift hits every series alike.
                for (int rep = -1; rep < o->repeat; ++rep) {
                    for (Series& s : series) {
                        if (progress)
                            fmt::print(stderr, "\rbench raster: {} frame {}/{}   ", s.name, rep + 1,
                                       o->repeat);
                        const auto start = std::chrono::steady_clock::now();
                        (void)rasterizer.render(s.config);
                        const double ms = std::chrono::duration<double, std::milli>(
                                              std::chrono::steady_clock::now() - start)
                                              .count();
                        if (rep < 0) continue;
                        double frame = 0.0;
                        for (const raster::PassTiming& t : rasterizer.passTimings()) {
                            if (!s.passes.count(t.name)) s.passOrder.push_back(t.name);
                            s.passes[t.name].push_back(t.ms);
                            frame += t.ms;
                        }
                        s.frames.push_back(frame);
                        s.renders.push_back(ms);
                    }
                }
                if (progress) fmt::print(stderr, "\r{:60}\r", "");

                fmt::print(
                    "bench raster: teapot {} ({} triangles), {}x{}, {}, {} frames each, "
                    "medians\n",
                    o->teapot, scene.triangleCount(), scene.camera.width, scene.camera.height,
                    rasterizer.glInfo().renderer, o->repeat);
                nlohmann::json j;
                j["triangles"] = scene.triangleCount();
                j["width"] = scene.camera.width;
                j["height"] = scene.camera.height;
                j["glRenderer"] = rasterizer.glInfo().renderer;
                j["repeat"] = o->repeat;
                for (const Series& s : series) {
                    nlohmann::json js;
                    for (const std::string& name : s.passOrder) {
                        const double ms = median(s.passes.at(name));
                        fmt::print("  {:<8} pass  {:<16} {:9.1f} ms\n", s.name, name, ms);
                        js["passes"][name] = ms;
                    }
                    fmt::print(
                        "  {:<8} frame {:<16} {:9.1f} ms   (render() with read-back "
                        "{:.1f} ms)\n",
                        s.name, "", median(s.frames), median(s.renders));
                    js["frameMs"] = median(s.frames);
                    js["renderMs"] = median(s.renders);
                    j["series"][s.name] = js;
                }
                const double ratio = median(series[1].frames) / median(series[2].frames);
                j["stencilOverNaive"] = ratio;
                if (!o->json.empty()) writeTextOutput(o->json, j.dump(2) + "\n");
                fmt::print("stencil/naive frame time: {:.3f} (goal <= 1.2)\n", ratio);
                return 0;
            }};
}

}  // namespace stencilref::cli
