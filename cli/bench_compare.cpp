// `stencilref bench compare`: our compare against idiff (openimageio-tools), whole processes on
// the same files, interleaved, medians of wall time and of peak RSS. The files are made here:
// two 3840×2160 RGBA float EXRs that differ in a known region, and a reference of the same
// colour carrying the AOVs and a virtual image, so that the full diagnosis runs too.

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"

extern char** environ;

namespace stencilref::cli {
namespace {

/// One whole process: wall seconds and peak resident memory.
struct ProcessRun {
    double seconds = 0.0;
    double peakBytes = 0.0;
    int status = -1;
};

/// Runs `argv` with stdout and stderr sent to /dev/null and waits for it.
ProcessRun runProcess(const std::vector<std::string>& argv) {
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
    const auto start = std::chrono::steady_clock::now();
    pid_t pid = 0;
    const int spawned = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (spawned != 0) throw Error(argv[0], fmt::format("cannot run: {}", std::strerror(spawned)));
    int status = 0;
    struct rusage usage {};
    if (wait4(pid, &status, 0, &usage) != pid)
        throw Error(argv[0], fmt::format("cannot wait for it: {}", std::strerror(errno)));
    ProcessRun r;
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    r.peakBytes = double(usage.ru_maxrss) * 1024.0;  // Linux reports KiB
    r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

/// A series of timed processes and their medians.
struct Series {
    std::string name;
    std::vector<std::string> argv;
    std::vector<double> seconds, peaks;
    /// Exit statuses that mean the run worked (the verdict is not ours to judge here).
    std::vector<int> expected;

    void run() {
        const ProcessRun r = runProcess(argv);
        if (std::find(expected.begin(), expected.end(), r.status) == expected.end())
            throw Error(argv[0], fmt::format("{} exited with {} (command: {})", name, r.status,
                                             fmt::join(argv, " ")));
        seconds.push_back(r.seconds);
        peaks.push_back(r.peakBytes);
    }
    double medianSeconds() const { return median(seconds); }
    double medianPeak() const { return median(peaks); }
};

double mib(double bytes) { return bytes / (1024.0 * 1024.0); }

/// The bench frame, render-like so that it compresses as renders do: a sky gradient, a
/// checkered ground (the receiver) with a shadow, a shaded box (the caster) and a mirror that
/// shows the ground. Linear colour, row 0 at the top. With `aovs`, the AOV channels, a virtual
/// image and the metadata of a one-sample ray-traced reference.
Image makeFrame(int width, int height, bool aovs) {
    Image im(width, height);
    const auto box = [&](double x0, double y0, double x1, double y1) {
        return std::array<int, 4>{int(x0 * width), int(y0 * height), int(x1 * width),
                                  int(y1 * height)};
    };
    const auto inside = [](const std::array<int, 4>& b, int x, int y) {
        return x >= b[0] && x < b[2] && y >= b[1] && y < b[3];
    };
    const auto caster = box(0.30, 0.25, 0.45, 0.60);
    const auto shadow = box(0.45, 0.60, 0.65, 0.80);
    const auto mirror = box(0.70, 0.15, 0.90, 0.70);
    const int horizon = int(0.45 * height);
    std::size_t mirrorC = 0, bouncesC = 0, idC = 0, receiverC = 0, shadowC = 0, layersC = 0, zC = 0,
                vr = 0, vg = 0, vb = 0;
    if (aovs) {
        mirrorC = im.addChannel(aov::kMirror);
        bouncesC = im.addChannel(aov::kBounces);
        idC = im.addChannel(aov::kObjectId);
        receiverC = im.addChannel(aov::kReceiver);
        shadowC = im.addChannel(aov::kShadow);
        layersC = im.addChannel(aov::kShadowLayers);
        zC = im.addChannel(aov::kZ, std::numeric_limits<float>::infinity());
        vr = im.addChannel(aov::virtualChannel(3, 'R'));
        vg = im.addChannel(aov::virtualChannel(3, 'G'));
        vb = im.addChannel(aov::virtualChannel(3, 'B'));
    }
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const float t = float(y) / float(height);
            std::array<float, 3> c = {0.3f + 0.2f * t, 0.45f + 0.15f * t, 0.8f};
            float id = 0.0f, receiver = 0.0f, inShadow = 0.0f, z = -1.0f;
            const bool ground = y >= horizon;
            if (ground) {
                const bool check = ((x / 64) + (y / 64)) % 2 == 0;
                const float k = check ? 1.1f : 0.9f;
                c = {0.35f * k, 0.5f * k, 0.2f * k};
                id = 1.0f, receiver = 1.0f, z = 10.0f + 0.01f * float(height - y);
                if (inside(shadow, x, y)) {
                    c = {c[0] * 0.5f, c[1] * 0.5f, c[2] * 0.5f};
                    inShadow = 1.0f;
                }
            }
            if (inside(caster, x, y)) {
                const float s = 0.6f + 0.4f * float(x - caster[0]) / float(caster[2] - caster[0]);
                c = {0.7f * s, 0.4f * s, 0.2f * s};
                id = 2.0f, receiver = 0.0f, inShadow = 0.0f, z = 6.0f;
            }
            const bool inMirror = inside(mirror, x, y);
            if (inMirror) {
                const float s = 0.8f + 0.2f * t;
                c = {0.3f * s, 0.42f * s, 0.2f * s};
                id = 1.0f, receiver = 1.0f, inShadow = 0.0f, z = 14.0f;
            }
            for (std::size_t k = 0; k < 3; ++k) im.at(k, x, y) = c[k];
            if (!aovs) continue;
            im.at(mirrorC, x, y) = inMirror ? 1.0f : 0.0f;
            im.at(bouncesC, x, y) = inMirror ? 1.0f : 0.0f;
            im.at(idC, x, y) = id;
            im.at(receiverC, x, y) = receiver;
            im.at(shadowC, x, y) = inShadow;
            im.at(layersC, x, y) = inShadow != 0.0f ? 2.0f : 0.0f;
            if (z > 0.0f) im.at(zC, x, y) = z;
            // The mirror's reflection over the whole frame: the ground seen upside down.
            const float v = 0.8f + 0.2f * (1.0f - t);
            im.at(vr, x, y) = inMirror ? c[0] : 0.3f * v;
            im.at(vg, x, y) = inMirror ? c[1] : 0.42f * v;
            im.at(vb, x, y) = inMirror ? c[2] : 0.2f * v;
        }
    if (aovs) {
        const std::vector<glm::vec2> centre = {{0.5f, 0.5f}};
        aov::Provenance p;
        p.renderer = "raytrace";
        p.sampleOffsets = centre;
        p.layers = true;
        p.sceneFile = "bench";
        p.sceneHash = "0000000000000000";
        p.shadowAlpha = 0.5f;
        aov::writeCommonMetadata(im.metadata(), p);
    }
    return im;
}

/// The known difference: part of the shadow blended a second time (half as bright again).
std::size_t darkenKnownRegion(Image& image) {
    const int x0 = int(0.50 * image.width()), x1 = int(0.60 * image.width());
    const int y0 = int(0.65 * image.height()), y1 = int(0.75 * image.height());
    for (int y = y0; y < y1; ++y)
        for (int x = x0; x < x1; ++x)
            for (std::size_t c = 0; c < 3; ++c) image.at(c, x, y) *= 0.5f;
    return std::size_t(x1 - x0) * std::size_t(y1 - y0);
}

/// Runs `make` in a forked child and gives what it returned (a pixel count); the child's
/// memory goes with it. Throws stencilref::Error when the child fails.
std::size_t makeFilesInAChild(const std::function<std::size_t()>& make) {
    int pipeEnds[2];
    if (pipe(pipeEnds) != 0) throw Error({}, "bench compare: cannot create a pipe");
    const pid_t pid = fork();
    if (pid < 0) throw Error({}, "bench compare: cannot fork");
    if (pid == 0) {
        close(pipeEnds[0]);
        int code = 0;
        try {
            const std::uint64_t n = make();
            code = write(pipeEnds[1], &n, sizeof n) == sizeof n ? 0 : 2;
        } catch (const std::exception& e) {
            std::fprintf(stderr, "stencilref: error: %s\n",
                         escapeControlCharacters(e.what()).c_str());
            code = 2;
        }
        _exit(code);
    }
    close(pipeEnds[1]);
    std::uint64_t n = 0;
    const bool got = read(pipeEnds[0], &n, sizeof n) == sizeof n;
    close(pipeEnds[0]);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!got || !WIFEXITED(status) || WEXITSTATUS(status) != 0)
        throw Error({}, "bench compare: making the bench files failed");
    return std::size_t(n);
}

}  // namespace

Command addBenchCompareCommand(CLI::App& bench) {
    struct Options {
        int width = 3840;
        int height = 2160;
        int repeat = 5;
        int perceptualRepeat = 1;
        std::string dir;
        std::string idiff = "idiff";
        std::string json;
    };
    auto o = std::make_shared<Options>();
    CLI::App* sub = bench.add_subcommand(
        "compare",
        "Time `stencilref compare` against idiff, whole processes on the same 3840x2160 RGBA "
        "float EXRs, interleaved: medians of wall time and peak RSS");
    sub->add_option("--width", o->width, "Image width")
        ->capture_default_str()
        ->check(integerIn(64, 16384));
    sub->add_option("--height", o->height, "Image height")
        ->capture_default_str()
        ->check(integerIn(64, 16384));
    sub->add_option("--repeat", o->repeat, "Timed runs of each command (medians are printed)")
        ->capture_default_str()
        ->check(integerIn(1, 100));
    sub->add_option("--perceptual-repeat", o->perceptualRepeat,
                    "Timed runs of the perceptual metric, after the others (0 = none)")
        ->capture_default_str()
        ->check(integerIn(0, 100));
    sub->add_option("--dir", o->dir,
                    "Folder for the bench files, kept afterwards (default: a temporary folder, "
                    "removed)")
        ->type_name("DIR");
    sub->add_option("--idiff", o->idiff, "The idiff to compare against")->capture_default_str();
    sub->add_option("--json", o->json,
                    "Also write the figures as JSON to FILE ('-' = stdout; default: none)")
        ->type_name("FILE");

    return {sub, [o] {
                namespace fs = std::filesystem;
                const bool keep = !o->dir.empty();
                const fs::path dir =
                    keep ? fs::path(o->dir)
                         : fs::temp_directory_path() /
                               fmt::format("stencilref-bench-compare-{}", ::getpid());
                fs::create_directories(dir);
                const bool text = o->json != "-";
                const auto say = [&](const std::string& line) {
                    if (text) fmt::print("{}\n", line);
                    std::fflush(stdout);
                };
                const std::string a = (dir / "a.exr").string(), b = (dir / "b.exr").string();
                const std::string ref = (dir / "reference_aovs.exr").string();
                const std::string diffMap = (dir / "diff.png").string();
                const std::string classMap = (dir / "classes.png").string();
                // The files are made in a child process: a process's peak RSS is passed on to
                // the programs it starts (the kernel carries it across fork and exec), so this
                // one must stay small for the measured peaks to be the programs' own.
                const std::size_t changed = makeFilesInAChild([&] {
                    Image image = makeFrame(o->width, o->height, false);
                    writeImage(image, a);
                    const std::size_t n = darkenKnownRegion(image);
                    writeImage(image, b);
                    image = Image();
                    writeImage(makeFrame(o->width, o->height, true), ref);
                    return n;
                });
                say(
                    fmt::format("bench compare: {}x{} RGBA float EXRs (zip) in {}, {} pixels "
                                "differ; medians of {} interleaved runs",
                                o->width, o->height, dir.string(), changed, o->repeat));

                const std::string self = fs::read_symlink("/proc/self/exe").string();
                std::vector<Series> series = {
                    {"idiff", {o->idiff, a, b}, {}, {}, {0, 1, 2}},
                    {"ours generic", {self, "compare", a, b, "--quiet"}, {}, {}, {0, 1}},
                    {"ours diagnosis + maps",
                     {self, "compare", ref, b, "--quiet", "--diff-map", diffMap, "--class-map",
                      classMap},
                     {},
                     {},
                     {0, 1}},
                    {"idiff -p", {o->idiff, "-p", a, b}, {}, {}, {0, 1, 2}},
                    {"ours --perceptual",
                     {self, "compare", a, b, "--quiet", "--perceptual"},
                     {},
                     {},
                     {0, 1}},
                };
                // One warm-up run of each (page cache, first loads), then the timed runs,
                // interleaved so that drift on a shared machine hits every series alike. The
                // perceptual metric, ten times slower in both tools, is timed apart.
                const std::size_t perceptual = 3;
                for (std::size_t k = 0; k < perceptual; ++k) runProcess(series[k].argv);
                for (int rep = 0; rep < o->repeat; ++rep)
                    for (std::size_t k = 0; k < perceptual; ++k) series[k].run();
                for (int rep = 0; rep < o->perceptualRepeat; ++rep)
                    for (std::size_t k = perceptual; k < series.size(); ++k) series[k].run();

                const Series& idiff = series[0];
                say("                              median s   peak RSS MiB   s / idiff   RSS / "
                    "idiff");
                for (const Series& s : series) {
                    if (s.seconds.empty()) continue;
                    const Series& base = s.name == "ours --perceptual" ? series[3] : idiff;
                    say(fmt::format("{:<28} {:9.3f}   {:12.1f}   {:9.3f}   {:9.3f}", s.name,
                                    s.medianSeconds(), mib(s.medianPeak()),
                                    s.medianSeconds() / base.medianSeconds(),
                                    s.medianPeak() / base.medianPeak()));
                }
                const double generic = series[1].medianSeconds() / idiff.medianSeconds();
                const double diagnosis = series[2].medianSeconds() / idiff.medianSeconds();
                const double memory = series[1].medianPeak() / idiff.medianPeak();
                say(
                    fmt::format("full diagnosis with both maps / idiff on the same colour: {:.3f} "
                                "(goal <= 1.5)",
                                diagnosis));
                say(fmt::format("peak RSS of the generic comparison / idiff's: {:.3f} (goal <= 1)",
                                memory));
                say(
                    fmt::format("ratio ours / idiff, generic comparison, whole process: {:.3f} "
                                "(goal <= 1.0)",
                                generic));

                if (!o->json.empty()) {
                    nlohmann::json j;
                    j["width"] = o->width;
                    j["height"] = o->height;
                    j["repeat"] = o->repeat;
                    j["changedPixels"] = changed;
                    j["series"] = nlohmann::json::array();
                    for (const Series& s : series)
                        j["series"].push_back({{"name", s.name},
                                               {"command", s.argv},
                                               {"seconds", s.seconds},
                                               {"peakBytes", s.peaks},
                                               {"medianSeconds", s.medianSeconds()},
                                               {"medianPeakBytes", s.medianPeak()}});
                    j["ratioGeneric"] = generic;
                    j["ratioDiagnosis"] = diagnosis;
                    j["ratioMemory"] = memory;
                    writeTextOutput(o->json, j.dump(2) + "\n");
                }
                if (!keep) fs::remove_all(dir);
                return 0;
            }};
}

}  // namespace stencilref::cli
