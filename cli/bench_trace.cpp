// `stencilref bench trace [SCENE]`: the ray tracer's throughput against a bare Embree loop that
// traces exactly the same rays (raytrace/bench.h), measured in one process (docs/performance.md).

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "cli/bench_scene.h"
#include "cli/commands.h"
#include "core/error.h"
#include "raytrace/bench.h"
#include "raytrace/raytrace.h"
#include "scenes/scenes.h"

namespace stencilref::cli {
namespace {

/// What `bench trace` was asked for.
struct BenchTraceOptions {
    std::string scene;  ///< a scene file; empty: the built-in bench scene
    int teapot = 125;   ///< the built-in scene's teapot subdivisions
    int repetitions = 5;
    std::string json;  ///< also write the report as JSON here ("-" = stdout); empty: no JSON
};

/// Mrays/s by kind of one run: rays over the seconds attributed to that kind.
struct Rates {
    double primary = 0, shadow = 0, reflection = 0, frame = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Rates, primary, shadow, reflection, frame)

/// Medians over repetitions of ours and the bare loop, for one thread count and layers setting.
struct Measurement {
    int threads = 0;
    bool layers = false;
    Rates oursMraysPerSecond, bareMraysPerSecond;
    raytrace::RayCounts rays;  ///< of the renderer's last run
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Measurement, threads, layers, oursMraysPerSecond,
                                   bareMraysPerSecond)

/// Rays per frame of the first measurement.
struct FrameRays {
    std::uint64_t primary = 0, shadow = 0, reflection = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(FrameRays, primary, shadow, reflection)

/// A figure at one and at two threads.
struct ByThreads {
    double oneThread = 0, twoThreads = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ByThreads, oneThread, twoThreads)

/// Frame scaling from one to two threads.
struct Scaling {
    double ours = 0, bare = 0;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(Scaling, ours, bare)

/// Everything `bench trace` measured; the JSON output is this, key for member.
struct BenchTraceReport {
    std::string scene;
    std::size_t triangles = 0;
    int width = 0, height = 0;
    int repetitions = 0;
    ByThreads buildSeconds;
    double embreeBytes = 0;
    FrameRays rays;
    std::vector<Measurement> runs;  ///< no layers at 1, 2 threads; then layers at 1, 2 threads
    double peakRssBytes = 0;
    double baselineRssBytes = 0;  ///< what the process held before the scene existed
    double memorySumBytes = 0;    ///< Embree + meshes + image and AOVs
    double memoryRatio = 0;       ///< peak RSS growth over memorySumBytes
    Scaling scaling;
    double ratioOursOverBareTwoThreads = 0;  ///< frame, no layers
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(BenchTraceReport, scene, triangles, width, height, repetitions,
                                   buildSeconds, embreeBytes, rays, runs, peakRssBytes,
                                   baselineRssBytes, memorySumBytes, memoryRatio, scaling,
                                   ratioOursOverBareTwoThreads)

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

Rates ratesOf(const raytrace::TimedRun& run) {
    auto rate = [](std::uint64_t rays, double seconds) {
        return seconds > 0.0 ? double(rays) / seconds * 1e-6 : 0.0;
    };
    const raytrace::TraceStats& s = run.stats;
    return {rate(s.rays.primary, run.phases.primary), rate(s.rays.shadow, run.phases.shadow),
            rate(s.rays.reflection, run.phases.reflection), s.mraysPerSecond()};
}

Rates medianRates(const std::vector<Rates>& runs) {
    std::vector<double> p, s, r, f;
    for (const Rates& x : runs) {
        p.push_back(x.primary);
        s.push_back(x.shadow);
        r.push_back(x.reflection);
        f.push_back(x.frame);
    }
    return {median(p), median(s), median(r), median(f)};
}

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
    m.oursMraysPerSecond = medianRates(ours);
    m.bareMraysPerSecond = medianRates(bare);
    return m;
}

/// Build time at 1 and 2 threads: medians over separate Tracers, each released.
ByThreads measureBuild(const scenes::Scene& scene, int repetitions) {
    ByThreads build;
    for (int t = 1; t <= 2; ++t) {
        std::vector<double> seconds;
        for (int r = 0; r < std::min(repetitions, 3); ++r) {
            const raytrace::Tracer tracer(scene, t);
            seconds.push_back(raytrace::buildSeconds(tracer));
        }
        (t == 1 ? build.oneThread : build.twoThreads) = median(seconds);
    }
    return build;
}

/// Prints the table of ours against bare, by kind of ray, at 1 and 2 threads.
void printRates(const std::vector<Measurement>& runs) {
    fmt::print(
        "Mrays/s               1 thread                 2 threads               scaling 1->2\n");
    fmt::print(
        "                 ours    bare  ours/bare    ours    bare  ours/bare    ours   bare\n");
    auto row = [&](const std::string& name, double Rates::*field, const Measurement& one,
                   const Measurement& two) {
        const double o1 = one.oursMraysPerSecond.*field, b1 = one.bareMraysPerSecond.*field;
        const double o2 = two.oursMraysPerSecond.*field, b2 = two.bareMraysPerSecond.*field;
        fmt::print(
            "{:<14} {:6.1f}  {:6.1f}  {:9.3f}  {:6.1f}  {:6.1f}  {:9.3f}  {:6.2f}x {:5.2f}x\n",
            name, o1, b1, b1 > 0 ? o1 / b1 : 0.0, o2, b2, b2 > 0 ? o2 / b2 : 0.0,
            o1 > 0 ? o2 / o1 : 0.0, b1 > 0 ? b2 / b1 : 0.0);
    };
    for (std::size_t l = 0; l < 2; ++l) {
        const Measurement& one = runs[2 * l];
        const Measurement& two = runs[2 * l + 1];
        const std::string suffix = l ? " +layers" : "";
        row("primary" + suffix, &Rates::primary, one, two);
        row("shadow" + suffix, &Rates::shadow, one, two);
        row("reflection" + suffix, &Rates::reflection, one, two);
        row("frame" + suffix, &Rates::frame, one, two);
    }
}

int runBenchTrace(const BenchTraceOptions& options) {
    // What the process holds before the scene exists: mostly the pages of the shared libraries
    // the executable links, none of it the ray tracer's (OSMesa and OpenImageIO are loaded only
    // by the commands that use them).
    BenchTraceReport report;
    report.baselineRssBytes = procStatusBytes("VmRSS");
    const scenes::Scene scene =
        options.scene.empty() ? makeBenchScene(options.teapot) : scenes::loadScene(options.scene);
    report.scene = options.scene.empty()
                       ? fmt::format("built-in bench scene (teapot {})", options.teapot)
                       : options.scene;
    report.triangles = scene.triangleCount();
    report.width = scene.camera.width;
    report.height = scene.camera.height;
    report.repetitions = options.repetitions;
    // With the JSON on stdout the text stays out of its way.
    const bool text = options.json != "-";
    if (text)
        fmt::print("bench trace: {}, {} triangles, {}x{}, spp 1, max depth 4, medians of {} runs\n",
                   report.scene, report.triangles, report.width, report.height, report.repetitions);
    std::fflush(stdout);

    report.buildSeconds = measureBuild(scene, options.repetitions);
    const raytrace::Tracer tracer(scene, 2);
    report.embreeBytes = double(raytrace::embreeBytes(tracer));
    if (text)
        fmt::print(
            "build (MEDIUM, robust): {:.3f} s at 1 thread, {:.3f} s at 2; Embree holds {:.1f} MiB "
            "({:.1f} bytes per triangle)\n",
            report.buildSeconds.oneThread, report.buildSeconds.twoThreads, mib(report.embreeBytes),
            report.embreeBytes / double(std::max<std::size_t>(1, report.triangles)));
    std::fflush(stdout);

    for (bool layers : {false, true})
        for (int threads : {1, 2})
            report.runs.push_back(measure(tracer, threads, layers, options.repetitions));
    const raytrace::RayCounts& rays = report.runs[0].rays;
    report.rays = {rays.primary, rays.shadow, rays.reflection};

    const double imageBytes = double(scene.camera.width) * double(scene.camera.height) *
                              sizeof(float) *
                              double(4 + 7);  // R, G, B, A and the 7 AOV channels (layers on)
    const double meshes = double(meshBytes(scene));
    report.memorySumBytes = report.embreeBytes + meshes + imageBytes;
    report.peakRssBytes = peakRssBytes();
    const double growth = report.peakRssBytes - report.baselineRssBytes;
    report.memoryRatio = growth / report.memorySumBytes;
    const Measurement& oneThread = report.runs[0];
    const Measurement& twoThreads = report.runs[1];
    report.scaling = {twoThreads.oursMraysPerSecond.frame / oneThread.oursMraysPerSecond.frame,
                      twoThreads.bareMraysPerSecond.frame / oneThread.bareMraysPerSecond.frame};
    report.ratioOursOverBareTwoThreads =
        twoThreads.oursMraysPerSecond.frame / twoThreads.bareMraysPerSecond.frame;

    if (text) {
        fmt::print("rays per frame: {} primary, {} shadow, {} reflection ({} in all)\n",
                   rays.primary, rays.shadow, rays.reflection, rays.total());
        printRates(report.runs);
        fmt::print(
            "peak RSS {:.1f} MiB = {:.1f} MiB before the scene (shared libraries) + {:.1f} MiB "
            "grown; RssAnon now {:.1f} MiB\n",
            mib(report.peakRssBytes), mib(report.baselineRssBytes), mib(growth),
            mib(procStatusBytes("RssAnon")));
        fmt::print(
            "peak RSS growth {:.1f} MiB vs Embree {:.1f} + meshes {:.1f} + image and AOVs {:.1f} "
            "= {:.1f} MiB: {:.2f}x (goal <= 1.25)\n",
            mib(growth), mib(report.embreeBytes), mib(meshes), mib(imageBytes),
            mib(report.memorySumBytes), report.memoryRatio);
        fmt::print(
            "frame scaling 1->2 threads: ours {:.2f}x, bare {:.2f}x, ours within {:.1f} % of bare "
            "(goal 5 %)\n",
            report.scaling.ours, report.scaling.bare,
            100.0 * std::abs(report.scaling.ours / report.scaling.bare - 1.0));
        fmt::print(
            "ratio ours / bare Embree at 2 threads (frame, no layers): {:.3f} (goal >= 0.8)\n",
            report.ratioOursOverBareTwoThreads);
        std::fflush(stdout);
    }
    if (!options.json.empty()) writeTextOutput(options.json, nlohmann::json(report).dump(2) + "\n");
    return 0;
}

}  // namespace

Command addBenchTraceCommand(CLI::App& bench) {
    auto options = std::make_shared<BenchTraceOptions>();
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
        ->check(integerIn(1, 400));
    sub->add_option("--repeat", options->repetitions, "Runs per figure (medians are printed)")
        ->capture_default_str()
        ->check(integerIn(1, 100));
    sub->add_option("--json", options->json,
                    "Also write the figures as JSON to FILE ('-' = stdout)")
        ->type_name("FILE");
    return {sub, [options] { return runBenchTrace(*options); }};
}

}  // namespace stencilref::cli
