// `stencilref bench trace [SCENE]`: the ray tracer's throughput against a bare Embree loop that
// traces exactly the same rays (raytrace/bench.h), measured in one process.

#include <sys/resource.h>

#include <algorithm>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/error.h"
#include "raytrace/bench.h"
#include "raytrace/raytrace.h"
#include "scenes/meshes.h"
#include "scenes/scenes.h"

namespace stencilref::cli {
namespace {

double mib(double bytes) { return bytes / (1024.0 * 1024.0); }

/// A field of /proc/self/status in bytes (VmRSS, VmHWM = peak RSS, RssAnon, RssFile), 0 if absent.
double procStatusBytes(const std::string& field) {
    std::ifstream status("/proc/self/status");
    std::string line;
    while (std::getline(status, line))
        if (line.rfind(field + ":", 0) == 0)
            return std::stod(line.substr(field.size() + 1)) * 1024.0;
    return 0.0;
}

/// Peak resident set size of this process in bytes (Linux reports KiB).
double peakRssBytes() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return double(usage.ru_maxrss) * 1024.0;
}

std::size_t meshBytes(const scenes::Scene& scene) {
    std::size_t bytes = 0;
    for (const scenes::Object& o : scene.objects) {
        const scenes::Mesh& m = o.mesh;
        bytes += m.positions.size() * sizeof(glm::vec3) + m.normals.size() * sizeof(glm::vec3) +
                 m.uvs.size() * sizeof(glm::vec2) + m.triangles.size() * sizeof(glm::uvec3);
    }
    return bytes;
}

/// Mrays/s by kind of one run: rays over the seconds attributed to that kind.
struct Rates {
    double primary = 0, shadow = 0, reflection = 0, frame = 0;
};

Rates ratesOf(const raytrace::TimedRun& run) {
    auto rate = [](std::uint64_t rays, double seconds) {
        return seconds > 0.0 ? double(rays) / seconds * 1e-6 : 0.0;
    };
    const raytrace::TraceStats& s = run.stats;
    return {rate(s.rays.primary, run.phases.primary), rate(s.rays.shadow, run.phases.shadow),
            rate(s.rays.reflection, run.phases.reflection), s.mraysPerSecond()};
}

/// Medians over repetitions of ours and the bare loop, for one thread count and layers setting.
struct Measurement {
    int threads = 0;
    bool layers = false;
    Rates ours, bare;
    raytrace::RayCounts rays;
};

Measurement measure(const raytrace::Tracer& tracer, int threads, bool layers, int repetitions) {
    raytrace::TraceConfig config;
    config.threads = threads;
    config.layers = layers;
    std::vector<Rates> ours, bare;
    Measurement m;
    m.threads = threads;
    m.layers = layers;
    for (int r = 0; r < repetitions; ++r) {
        // Interleaved, so that both see the same machine state (the second core is shared).
        const raytrace::TimedRun rendered = raytrace::renderTimed(tracer, config);
        ours.push_back(ratesOf(rendered));
        m.rays = rendered.stats.rays;
        const raytrace::TimedRun bareRun = raytrace::traceBare(tracer, config);
        if (bareRun.stats.rays.total() != rendered.stats.rays.total())
            throw stencilref::Error(
                "", fmt::format("bench: the bare loop traced {} rays, the renderer {}",
                                bareRun.stats.rays.total(), rendered.stats.rays.total()));
        bare.push_back(ratesOf(bareRun));
    }
    auto med = [](const std::vector<Rates>& runs) {
        std::vector<double> p, s, r, f;
        for (const Rates& x : runs) {
            p.push_back(x.primary);
            s.push_back(x.shadow);
            r.push_back(x.reflection);
            f.push_back(x.frame);
        }
        return Rates{median(p), median(s), median(r), median(f)};
    };
    m.ours = med(ours);
    m.bare = med(bare);
    return m;
}

nlohmann::json ratesJson(const Rates& r) {
    return {{"primary", r.primary},
            {"shadow", r.shadow},
            {"reflection", r.reflection},
            {"frame", r.frame}};
}

}  // namespace

Command addBenchTraceCommand(CLI::App& bench) {
    struct Options {
        std::string scene;
        int teapot = 125;
        int repetitions = 5;
        std::string json;
    };
    auto options = std::make_shared<Options>();
    CLI::App* sub = bench.add_subcommand(
        "trace",
        "Ray tracer Mrays/s against a bare Embree loop tracing the same rays, 1 and 2 "
        "threads, build time and peak memory");
    sub->add_option("scene", options->scene,
                    "Scene file (default: the built-in bench scene, a teapot on a ground grid "
                    "with a mirror, 1920x1080)")
        ->check(CLI::ExistingFile);
    sub->add_option("--teapot", options->teapot,
                    "Built-in scene: teapot subdivisions per patch side (125 = about 1M triangles)")
        ->capture_default_str()
        ->check(CLI::Range(1, 400));
    sub->add_option("--repeat", options->repetitions, "Runs per figure (medians are printed)")
        ->capture_default_str()
        ->check(CLI::Range(1, 100));
    sub->add_option("--json", options->json,
                    "Also write the figures as JSON to FILE ('-' = stdout)")
        ->type_name("FILE");

    return {sub, [options] {
                // What the process holds before the scene exists: mostly the pages of the
                // shared libraries the one executable links (OSMesa's LLVM, OpenImageIO's
                // plug-ins), none of it the ray tracer's.
                const double baselineRss = procStatusBytes("VmRSS");
                const scenes::Scene scene = options->scene.empty()
                                                ? scenes::makeBenchScene(options->teapot)
                                                : scenes::loadScene(options->scene);
                const std::string sceneName =
                    options->scene.empty()
                        ? fmt::format("built-in bench scene (teapot {})", options->teapot)
                        : options->scene;
                const bool text = options->json != "-";
                auto say = [&](const std::string& line) {
                    if (text) fmt::print("{}\n", line);
                    std::fflush(stdout);
                };
                say(
                    fmt::format("bench trace: {}, {} triangles, {}x{}, spp 1, max depth 4, "
                                "medians of {} runs",
                                sceneName, scene.triangleCount(), scene.camera.width,
                                scene.camera.height, options->repetitions));

                // Build time at 1 and 2 threads (separate Tracers, each released), then the
                // Tracer the renders use.
                double build[2] = {0, 0};
                for (int t = 1; t <= 2; ++t) {
                    std::vector<double> seconds;
                    for (int r = 0; r < std::min(options->repetitions, 3); ++r) {
                        const raytrace::Tracer tracer(scene, t);
                        seconds.push_back(raytrace::buildSeconds(tracer));
                    }
                    build[t - 1] = median(seconds);
                }
                const raytrace::Tracer tracer(scene, 2);
                const double embreeBytes = double(raytrace::embreeBytes(tracer));
                say(fmt::format(
                    "build (MEDIUM, robust): {:.3f} s at 1 thread, {:.3f} s at 2; "
                    "Embree holds {:.1f} MiB ({:.1f} bytes per triangle)",
                    build[0], build[1], mib(embreeBytes),
                    embreeBytes / double(std::max<std::size_t>(1, scene.triangleCount()))));

                std::vector<Measurement> runs;
                for (bool layers : {false, true})
                    for (int threads : {1, 2})
                        runs.push_back(measure(tracer, threads, layers, options->repetitions));

                const raytrace::RayCounts& rays = runs[0].rays;
                say(fmt::format("rays per frame: {} primary, {} shadow, {} reflection ({} in all)",
                                rays.primary, rays.shadow, rays.reflection, rays.total()));
                say("Mrays/s               1 thread                 2 threads               "
                    "scaling 1->2");
                say("                 ours    bare  ours/bare    ours    bare  ours/bare    "
                    "ours   bare");
                auto row = [&](const char* name, double Rates::*field, const Measurement& one,
                               const Measurement& two) {
                    const double o1 = one.ours.*field, b1 = one.bare.*field;
                    const double o2 = two.ours.*field, b2 = two.bare.*field;
                    say(fmt::format(
                        "{:<14} {:6.1f}  {:6.1f}  {:9.3f}  {:6.1f}  {:6.1f}  {:9.3f}  "
                        "{:6.2f}x {:5.2f}x",
                        name, o1, b1, b1 > 0 ? o1 / b1 : 0.0, o2, b2, b2 > 0 ? o2 / b2 : 0.0,
                        o1 > 0 ? o2 / o1 : 0.0, b1 > 0 ? b2 / b1 : 0.0));
                };
                for (int l = 0; l < 2; ++l) {
                    const Measurement& one = runs[std::size_t(2 * l)];
                    const Measurement& two = runs[std::size_t(2 * l + 1)];
                    const char* suffix = l ? " +layers" : "";
                    row(fmt::format("primary{}", suffix).c_str(), &Rates::primary, one, two);
                    row(fmt::format("shadow{}", suffix).c_str(), &Rates::shadow, one, two);
                    row(fmt::format("reflection{}", suffix).c_str(), &Rates::reflection, one, two);
                    row(fmt::format("frame{}", suffix).c_str(), &Rates::frame, one, two);
                }

                const double imageBytes =
                    double(scene.camera.width) * double(scene.camera.height) * sizeof(float) *
                    double(4 + 7);  // R, G, B, A and the 7 AOV channels (layers on)
                const double meshes = double(meshBytes(scene));
                const double sum = embreeBytes + meshes + imageBytes;
                const double rss = peakRssBytes();
                const double growth = rss - baselineRss;
                say(fmt::format(
                    "peak RSS {:.1f} MiB = {:.1f} MiB before the scene (shared "
                    "libraries) + {:.1f} MiB grown; RssAnon now {:.1f} MiB",
                    mib(rss), mib(baselineRss), mib(growth), mib(procStatusBytes("RssAnon"))));
                say(
                    fmt::format("peak RSS growth {:.1f} MiB vs Embree {:.1f} + meshes {:.1f} + "
                                "image and AOVs {:.1f} = {:.1f} MiB: {:.2f}x (goal <= 1.25)",
                                mib(growth), mib(embreeBytes), mib(meshes), mib(imageBytes),
                                mib(sum), growth / sum));
                const double oursScaling = runs[1].ours.frame / runs[0].ours.frame;
                const double bareScaling = runs[1].bare.frame / runs[0].bare.frame;
                say(fmt::format(
                    "frame scaling 1->2 threads: ours {:.2f}x, bare {:.2f}x, "
                    "ours within {:.1f} % of bare (goal 5 %)",
                    oursScaling, bareScaling, 100.0 * std::abs(oursScaling / bareScaling - 1.0)));
                const double ratio = runs[1].ours.frame / runs[1].bare.frame;
                say(
                    fmt::format("ratio ours / bare Embree at 2 threads (frame, no layers): {:.3f} "
                                "(goal >= 0.8)",
                                ratio));

                if (!options->json.empty()) {
                    nlohmann::json j;
                    j["scene"] = sceneName;
                    j["triangles"] = scene.triangleCount();
                    j["width"] = scene.camera.width;
                    j["height"] = scene.camera.height;
                    j["repetitions"] = options->repetitions;
                    j["build_seconds"] = {{"1", build[0]}, {"2", build[1]}};
                    j["embree_bytes"] = embreeBytes;
                    j["rays"] = {{"primary", rays.primary},
                                 {"shadow", rays.shadow},
                                 {"reflection", rays.reflection}};
                    j["runs"] = nlohmann::json::array();
                    for (const Measurement& m : runs)
                        j["runs"].push_back({{"threads", m.threads},
                                             {"layers", m.layers},
                                             {"ours_mrays_per_second", ratesJson(m.ours)},
                                             {"bare_mrays_per_second", ratesJson(m.bare)}});
                    j["peak_rss_bytes"] = rss;
                    j["baseline_rss_bytes"] = baselineRss;
                    j["memory_sum_bytes"] = sum;
                    j["memory_ratio"] = growth / sum;
                    j["scaling"] = {{"ours", oursScaling}, {"bare", bareScaling}};
                    j["ratio_ours_over_bare_2_threads"] = ratio;
                    writeTextOutput(options->json, j.dump(2) + "\n");
                }
                return 0;
            }};
}

}  // namespace stencilref::cli
