// The suite runner: scenes in parallel jobs, each scene's references, variants and comparisons
// in order on one thread, its rows checked against the scene's expectations.

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include <OpenImageIO/oiioversion.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/error.h"
#include "core/image.h"
#include "raster/raster.h"
#include "raytrace/raytrace.h"
#include "scenes/limits.h"
#include "validate/expectations.h"
#include "validate/validate.h"

namespace stencilref::validate {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::vector<fs::path> listScenes(const std::vector<fs::path>& inputs) {
    std::set<fs::path> scenes;
    for (const fs::path& input : inputs) {
        std::error_code ec;
        const fs::file_status status = fs::status(input, ec);
        if (fs::is_directory(status)) {
            for (const fs::directory_entry& entry : fs::directory_iterator(input))
                if (entry.is_regular_file() && entry.path().extension() == ".json")
                    scenes.insert(entry.path().lexically_normal());
        } else if (fs::is_regular_file(status)) {
            scenes.insert(input.lexically_normal());
        } else {
            throw Error(input.string(), fs::exists(status) ? "neither a scene file nor a folder"
                                                           : "no such file or folder");
        }
    }
    return {scenes.begin(), scenes.end()};
}

std::vector<fs::path> shardScenes(const std::vector<fs::path>& scenes, const Shard& shard) {
    std::vector<fs::path> mine;
    for (std::size_t k = std::size_t(shard.index - 1); k < scenes.size();
         k += std::size_t(shard.count))
        mine.push_back(scenes[k]);
    return mine;
}

bool globMatch(std::string_view pattern, std::string_view name) {
    if (pattern.empty()) return name.empty();
    if (pattern[0] == '*') {
        for (std::size_t k = 0; k <= name.size(); ++k)
            if (globMatch(pattern.substr(1), name.substr(k))) return true;
        return false;
    }
    if (name.empty()) return false;
    if (pattern[0] == '?') return globMatch(pattern.substr(1), name.substr(1));
    if (pattern[0] == '[') {
        const std::size_t close = pattern.find(']', 2);
        if (close != std::string_view::npos) {
            std::string_view set = pattern.substr(1, close - 1);
            const bool negate = set[0] == '!';
            if (negate) set.remove_prefix(1);
            bool in = false;
            for (std::size_t k = 0; k < set.size(); ++k) {
                if (k + 2 < set.size() && set[k + 1] == '-') {
                    in = in || (name[0] >= set[k] && name[0] <= set[k + 2]);
                    k += 2;
                } else {
                    in = in || name[0] == set[k];
                }
            }
            return in != negate && globMatch(pattern.substr(close + 1), name.substr(1));
        }
    }
    return pattern[0] == name[0] && globMatch(pattern.substr(1), name.substr(1));
}

namespace {

/// A scene over its time budget.
struct TimedOut {};

/// What every scene job shares.
struct Context {
    const SuiteOptions& options;
    int threadsPerJob = 1;
};

/// The settings of one expectation set's reference.
raytrace::TraceConfig referenceConfig(const Context& ctx, const scenes::ExpectationSet& set) {
    raytrace::TraceConfig config;
    config.spp = ctx.options.spp;
    if (set.reference.maxDepth) config.maxDepth = *set.reference.maxDepth;
    config.layers = true;
    config.virtualImages = true;
    config.threads = ctx.threadsPerJob;
    config.memoryLimit = ctx.options.memoryLimit;
    return config;
}

std::string referenceWords(const raytrace::TraceConfig& config) {
    return fmt::format("max depth {}, spp {}", config.maxDepth, config.spp);
}

compare::CompareConfig compareConfig(const Context& ctx, const scenes::ThresholdOverrides& t) {
    compare::CompareConfig config;
    if (t.fail) config.failThreshold = *t.fail;
    if (t.warn) config.warnThreshold = *t.warn;
    if (t.failPercent) config.failPercent = *t.failPercent;
    if (t.edgeRadius) config.edgeRadius = *t.edgeRadius;
    if (t.edgeBudget) config.edgeBudget = *t.edgeBudget;
    config.keepClassMap = true;
    config.threads = ctx.threadsPerJob;
    return config;
}

/// The thresholds of `config` as compare's flags, where they differ from the defaults, each
/// exactly (formatNumber): the command must reproduce the comparison, not a rounded one.
std::string thresholdFlags(const compare::CompareConfig& config) {
    const compare::CompareConfig defaults;
    std::string flags;
    if (config.failThreshold != defaults.failThreshold)
        flags += " --fail " + formatNumber(config.failThreshold);
    if (config.warnThreshold != defaults.warnThreshold)
        flags += " --warn " + formatNumber(config.warnThreshold);
    if (config.failPercent) flags += " --fail-percent " + formatNumber(*config.failPercent);
    if (config.edgeRadius != defaults.edgeRadius)
        flags += fmt::format(" --edge-radius {}", config.edgeRadius);
    if (config.edgeBudget != defaults.edgeBudget)
        flags += " --edge-budget " + formatNumber(config.edgeBudget);
    return flags;
}

std::string variantFlags(const std::string& variant) {
    if (variant == "stencil" || variant == "naive") return " --variant " + variant;
    std::string flags;
    const auto protections = raster::protectionsFromName(variant);
    for (const std::string& toggle : protections->disabledNames()) flags += " --" + toggle;
    return flags;
}

/// `text` as one POSIX shell word: as it is when it holds only safe characters, else in single
/// quotes.
std::string shellQuote(const std::string& text) {
    const bool safe = !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("/._-+,=:", c);
    });
    if (safe) return text;
    std::string quoted = "'";
    for (const char c : text) quoted += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return quoted + "'";
}

/// The outcome of `row` against `expectation`: status and message.
void judge(Row& row, const scenes::VariantExpectation& expectation, compare::Status verdict,
           const std::string& reason) {
    if (expectation.pass) {
        row.expected = "pass";
        if (verdict == compare::Status::Fail) {
            row.status = RowStatus::Fail;
            row.message = "expected to pass; " + reason;
        }
        return;
    }
    row.expected = fmt::format("{}", fmt::join(expectation.classes, ", "));
    std::vector<std::string> missing, unexpected;
    for (const ClassCount& c : row.classes) {
        if (c.expected && !c.fails)
            missing.push_back(c.pixels == 0
                                  ? c.name + " (0 px)"
                                  : fmt::format("{} ({} px, within its budget)", c.name, c.pixels));
        if (!c.expected && c.fails)
            unexpected.push_back(fmt::format("{} ({} px)", c.name, c.pixels));
    }
    for (const std::string& name : expectation.classes)
        if (std::none_of(row.classes.begin(), row.classes.end(),
                         [&](const ClassCount& c) { return c.name == name; }))
            missing.push_back(name + " (0 px)");
    std::vector<std::string> parts;
    if (!missing.empty()) parts.push_back(fmt::format("not caught: {}", fmt::join(missing, ", ")));
    if (!unexpected.empty())
        parts.push_back(fmt::format("unexpected: {}", fmt::join(unexpected, ", ")));
    if (!parts.empty()) {
        row.status = RowStatus::Fail;
        row.message = fmt::format("{}", fmt::join(parts, "; "));
    }
}

/// Every class with pixels or listed in `expectation`, in class order.
std::vector<ClassCount> classCounts(const compare::CompareResult& result,
                                    const compare::CompareConfig& config,
                                    const scenes::VariantExpectation& expectation) {
    const std::vector<compare::ArtifactClass> failing = compare::failingClasses(result, config);
    std::vector<ClassCount> counts;
    if (!result.diagnosis.ran) return counts;
    for (int k = 1; k <= compare::kClassCount; ++k) {
        const auto cls = compare::ArtifactClass(k);
        ClassCount c;
        c.name = compare::className(cls);
        c.pixels = result.diagnosis.of(cls).pixels;
        if (const auto& box = result.diagnosis.of(cls).box)
            c.box = PixelBox{box->x0, box->y0, box->x1, box->y1};
        c.fails = std::find(failing.begin(), failing.end(), cls) != failing.end();
        c.expected = std::find(expectation.classes.begin(), expectation.classes.end(), c.name) !=
                     expectation.classes.end();
        if (c.pixels > 0 || c.expected) counts.push_back(c);
    }
    return counts;
}

RowMetrics rowMetrics(const compare::Metrics& m) {
    RowMetrics r;
    r.meanError = m.meanError * 255.0;
    r.maxError = m.maxError.value * 255.0;
    r.maxX = m.maxError.x;
    r.maxY = m.maxError.y;
    r.rmse = m.rmse * 255.0;
    r.psnr = m.psnr;
    r.p99 = m.p99 * 255.0;
    r.pixels = m.pixels;
    r.pixelsOverWarn = m.pixelsOverWarn;
    r.pixelsOverFail = m.pixelsOverFail;
    return r;
}

/// One scene's work: load, references, variants, comparisons.
class SceneJob {
public:
    SceneJob(const Context& ctx, const fs::path& file) : m_ctx(ctx), m_file(file) {
        m_name = file.stem().string();
        if (ctx.options.timeoutSeconds > 0.0)
            m_deadline =
                Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                   std::chrono::duration<double>(ctx.options.timeoutSeconds));
    }

    /// Runs the scene; every failure becomes an errored row.
    void run() {
        const auto start = Clock::now();
        try {
            m_scene = std::make_unique<scenes::Scene>(
                scenes::loadScene(m_file, {m_ctx.options.memoryLimit}));
            checkExpectations(*m_scene);
            std::vector<scenes::ExpectationSet> sets = m_scene->expectations;
            if (sets.empty()) sets.push_back(defaultSet());
            for (std::size_t s = 0; s < sets.size(); ++s) runSet(int(s), sets[s]);
        } catch (const TimedOut&) {
            errorRow(fmt::format("over the time limit of {} s",
                                 formatNumber(m_ctx.options.timeoutSeconds)));
        } catch (const std::exception& e) {
            errorRow(e.what());
        }
        // GL contexts and Embree scenes are released on the thread that made them.
        if (m_rasterizer) m_glInfo = m_rasterizer->glInfo();
        m_rasterizer.reset();
        m_tracer.reset();
        m_scene.reset();
        m_seconds = std::chrono::duration<double>(Clock::now() - start).count();
    }

    std::vector<Row>& rows() { return m_rows; }
    std::vector<GoldenCheck>& goldens() { return m_goldens; }
    double seconds() const { return m_seconds; }
    const std::string& name() const { return m_name; }
    const std::string& isa() const { return m_isa; }
    const std::string& embree() const { return m_embree; }
    const std::optional<raster::GlInfo>& glInfo() const { return m_glInfo; }

private:
    static scenes::ExpectationSet defaultSet() {
        scenes::ExpectationSet set;
        scenes::VariantExpectation stencil;
        stencil.variant = "stencil";
        stencil.pass = true;
        set.expect.push_back(stencil);
        return set;
    }

    void checkTime() const {
        if (m_deadline && Clock::now() > *m_deadline) throw TimedOut{};
    }

    /// The folder of set `s`'s files, relative to the report folder.
    fs::path setDir(int s) const { return fs::path(m_name) / std::to_string(s); }

    /// Writes `image` as `<stem>.exr` and `<stem>.png` in set `s`'s folder.
    std::pair<std::string, std::string> writePair(const Image& image, int s,
                                                  const std::string& stem) {
        const fs::path dir = setDir(s);
        fs::create_directories(m_ctx.options.outDir / dir);
        const fs::path exr = dir / (stem + ".exr"), png = dir / (stem + ".png");
        writeImage(image, m_ctx.options.outDir / exr);
        writeImage(image, m_ctx.options.outDir / png);
        return {exr.generic_string(), png.generic_string()};
    }

    Image renderReference(const raytrace::TraceConfig& config) {
        if (!m_tracer) m_tracer = std::make_unique<raytrace::Tracer>(*m_scene, m_ctx.threadsPerJob);
        raytrace::TraceConfig timed = config;
        timed.progress = [this](float) { checkTime(); };
        Image image = m_tracer->render(timed);
        const auto& meta = image.metadata();
        if (auto it = meta.find(aov::kMetaCpuIsa); it != meta.end()) m_isa = it->second;
        if (auto it = meta.find(aov::kMetaEmbreeVersion); it != meta.end()) m_embree = it->second;
        return image;
    }

    void runSet(int s, const scenes::ExpectationSet& set) {
        checkTime();
        const raytrace::TraceConfig traceConfig = referenceConfig(m_ctx, set);
        const Image reference = renderReference(traceConfig);
        const auto [refExr, refPng] = writePair(reference, s, "reference");
        checkGolden(s, reference);

        std::vector<scenes::VariantExpectation> variants = set.expect;
        if (std::none_of(variants.begin(), variants.end(),
                         [](const auto& v) { return v.variant == "stencil"; }))
            variants.insert(variants.begin(), defaultSet().expect[0]);
        std::sort(variants.begin(), variants.end(),
                  [](const auto& a, const auto& b) { return a.variant < b.variant; });

        const std::string traceCmd =
            fmt::format("stencilref trace {} -o {} --layers --virtual --spp {} --max-depth {}",
                        sceneArgument(), refExr, traceConfig.spp, traceConfig.maxDepth);
        for (const scenes::VariantExpectation& v : variants) {
            checkTime();
            const auto start = Clock::now();
            Row row;
            row.scene = m_name;
            row.sceneFile = m_file.generic_string();
            row.set = s;
            row.reference = referenceWords(traceConfig);
            row.variant = v.variant;
            row.images.reference = refPng;
            row.images.referenceExr = refExr;
            try {
                std::optional<Image> test = testImage(v.variant, row);
                if (!test) continue;
                compareRow(row, reference, *test, set, v, s);
                row.commands.insert(row.commands.begin(), traceCmd);
            } catch (const TimedOut&) {
                throw;
            } catch (const std::exception& e) {
                row.status = RowStatus::Error;
                row.message = e.what();
            }
            row.seconds = std::chrono::duration<double>(Clock::now() - start).count();
            m_rows.push_back(std::move(row));
        }
    }

    /// The image to judge: the rasterizer's, or the user's from testDir (nullopt: the user
    /// gave none for this variant, which is then left out; the stencil image is required).
    std::optional<Image> testImage(const std::string& variant, Row& row) {
        if (m_ctx.options.testDir.empty()) {
            raster::RasterConfig config;
            config.protections = *raster::protectionsFromName(variant);
            config.spp = m_ctx.options.spp;
            if (!m_rasterizer)
                m_rasterizer =
                    std::make_unique<raster::Rasterizer>(*m_scene, 0, m_ctx.options.memoryLimit);
            row.commands.push_back(fmt::format(
                "stencilref raster {}{} --spp {} -o {}", sceneArgument(), variantFlags(variant),
                config.spp, (setDir(row.set) / (variant + ".exr")).generic_string()));
            return m_rasterizer->render(config);
        }
        const std::string stem = variant == "stencil" ? m_name : m_name + "." + variant;
        for (const char* ext : {".exr", ".png"}) {
            const fs::path file = m_ctx.options.testDir / (stem + ext);
            if (fs::exists(file)) {
                row.commands.push_back("# the image under test: " + file.string());
                return readImage(file);
            }
        }
        if (variant != "stencil") return std::nullopt;
        throw Error((m_ctx.options.testDir / (stem + ".png")).string(),
                    "no image for the scene (expected " + stem + ".png or " + stem + ".exr)");
    }

    void compareRow(Row& row, const Image& reference, const Image& test,
                    const scenes::ExpectationSet& set, const scenes::VariantExpectation& v, int s) {
        const std::string stem = m_ctx.options.testDir.empty() ? v.variant : "test." + v.variant;
        const auto [testExr, testPng] = writePair(test, s, stem);
        row.images.test = testPng;
        row.images.testExr = testExr;

        compare::CompareConfig config = compareConfig(m_ctx, set.thresholds);
        config.referenceName = refName(s);
        config.testName = testExr;
        const compare::CompareResult result = compare::compare(reference, test, config);
        row.verdict = compare::statusName(result.status);
        row.reason = result.reason;
        row.metrics = rowMetrics(result.metrics);
        row.classes = classCounts(result, config, v);
        judge(row, v, result.status, result.reason);

        const fs::path dir = setDir(s);
        const fs::path diff = dir / (stem + ".diff.png"), classes = dir / (stem + ".classes.png");
        writeImage(compare::makeDiffMap(reference, test, config, kDiffScale),
                   m_ctx.options.outDir / diff);
        writeImage(compare::makeClassMap(reference, result), m_ctx.options.outDir / classes);
        row.images.diff = diff.generic_string();
        row.images.classes = classes.generic_string();
        row.images.diffScale = kDiffScale;
        row.commands.push_back(
            fmt::format("stencilref compare {} {}{} --diff-map {} --diff-scale {:g} --class-map {}",
                        refName(s), testExr, thresholdFlags(config), diff.generic_string(),
                        kDiffScale, classes.generic_string()));
    }

    /// The scene file as the row's commands name it: relative to the report folder, where the
    /// commands run, quoted for a POSIX shell.
    std::string sceneArgument() const {
        std::error_code ec;
        fs::path relative =
            fs::relative(fs::absolute(m_file), fs::absolute(m_ctx.options.outDir), ec);
        if (ec || relative.empty()) relative = fs::absolute(m_file);
        return shellQuote(relative.generic_string());
    }

    std::string refName(int s) const { return (setDir(s) / "reference.exr").generic_string(); }

    fs::path goldenPath(int s) const {
        const fs::path dir = m_ctx.options.goldenDir.empty() ? m_file.parent_path() / "goldens"
                                                             : m_ctx.options.goldenDir;
        return dir / fmt::format("{}.{}.exr", m_name, s);
    }

    void checkGolden(int s, const Image& reference);

    void errorRow(const std::string& message) {
        Row row;
        row.scene = m_name;
        row.sceneFile = m_file.generic_string();
        row.variant = "-";
        row.status = RowStatus::Error;
        row.message = message;
        m_rows.push_back(std::move(row));
    }

    static constexpr double kDiffScale = 10.0;

    const Context& m_ctx;
    fs::path m_file;
    std::string m_name;
    std::optional<Clock::time_point> m_deadline;
    std::unique_ptr<scenes::Scene> m_scene;
    std::unique_ptr<raytrace::Tracer> m_tracer;
    std::unique_ptr<raster::Rasterizer> m_rasterizer;
    std::optional<raster::GlInfo> m_glInfo;
    std::vector<Row> m_rows;
    std::vector<GoldenCheck> m_goldens;
    std::string m_isa, m_embree;
    double m_seconds = 0.0;
};

/// Whether `golden` and `fresh` have the same channels (by name, in any order) holding the same
/// bits (NaN payloads aside: a NaN equals a NaN). Returns what differs first, or empty.
std::string firstDifference(const Image& golden, const Image& fresh) {
    if (golden.width() != fresh.width() || golden.height() != fresh.height())
        return fmt::format("the size ({}x{} against {}x{})", fresh.width(), fresh.height(),
                           golden.width(), golden.height());
    std::vector<std::string> a = golden.channelNames(), b = fresh.channelNames();
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    if (a != b)
        return fmt::format("the channels ({} against the golden's {})", fmt::join(b, ","),
                           fmt::join(a, ","));
    for (const std::string& name : a) {
        const auto x = golden.channel(name), y = fresh.channel(name);
        for (std::size_t k = 0; k < x.size(); ++k)
            if (!(x[k] == y[k] || (std::isnan(x[k]) && std::isnan(y[k]))))
                return fmt::format("channel {} at pixel ({}, {})", name,
                                   k % std::size_t(golden.width()),
                                   k / std::size_t(golden.width()));
    }
    return {};
}

std::string metaOf(const Image& image, const char* key) {
    const auto it = image.metadata().find(key);
    return it == image.metadata().end() ? std::string() : it->second;
}

void SceneJob::checkGolden(int s, const Image& reference) {
    const fs::path path = goldenPath(s);
    if (m_ctx.options.updateGoldens) {
        fs::create_directories(path.parent_path());
        writeImage(reference, path);
        return;
    }
    if (!m_ctx.options.checkGoldens) return;
    GoldenCheck check;
    check.scene = m_name;
    check.set = s;
    try {
        const Image golden = readImage(path);
        const std::string isa = metaOf(golden, aov::kMetaCpuIsa);
        const std::string embree = metaOf(golden, aov::kMetaEmbreeVersion);
        check.exact = isa == metaOf(reference, aov::kMetaCpuIsa) &&
                      embree == metaOf(reference, aov::kMetaEmbreeVersion);
        if (check.exact) {
            const std::string differs = firstDifference(golden, reference);
            if (!differs.empty()) {
                check.status = RowStatus::Fail;
                check.message =
                    fmt::format("{} differs from the golden {}", differs, path.string());
            }
        } else {
            check.why = fmt::format(
                "the golden was made with {} and Embree {}, this run uses {} "
                "and Embree {}",
                isa, embree, metaOf(reference, aov::kMetaCpuIsa),
                metaOf(reference, aov::kMetaEmbreeVersion));
            compare::CompareConfig config = compareConfig(m_ctx, {});
            config.keepClassMap = false;
            config.referenceName = path.string();
            config.testName = refName(s);
            const compare::CompareResult result = compare::compare(golden, reference, config);
            if (result.status == compare::Status::Fail) {
                check.status = RowStatus::Fail;
                check.message = result.reason;
            }
        }
    } catch (const std::exception& e) {
        check.status = RowStatus::Error;
        check.message = e.what();
    }
    m_goldens.push_back(std::move(check));
}

/// The CPU's model name from /proc/cpuinfo ("unknown" elsewhere).
std::string cpuModel() {
    std::ifstream in("/proc/cpuinfo");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("model name", 0) == 0)
            if (const std::size_t colon = line.find(':'); colon != std::string::npos)
                return line.substr(line.find_first_not_of(' ', colon + 1));
    return "unknown";
}

double processCpuSeconds() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) {
        return double(t.tv_sec) + double(t.tv_usec) * 1e-6;
    };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

}  // namespace

Report runSuite(const SuiteOptions& options) {
    const auto start = Clock::now();
    const double cpuStart = processCpuSeconds();
    const std::vector<fs::path> all = listScenes(options.inputs);
    if (all.empty()) throw Error("validate", "no scene files in the inputs given");
    std::vector<fs::path> scenes = options.shard ? shardScenes(all, *options.shard) : all;
    if (!options.only.empty())
        std::erase_if(
            scenes, [&](const fs::path& p) { return !globMatch(options.only, p.stem().string()); });

    Report report;
    report.settings.toolVersion = toolVersion();
    report.settings.spp = options.spp;
    report.settings.testMode = !options.testDir.empty();
    if (options.shard)
        report.settings.shard = fmt::format("{}/{}", options.shard->index, options.shard->count);
    for (const fs::path& p : all) report.settings.scenes.push_back(p.generic_string());
    report.goldensUpdated = options.updateGoldens;

    const int hardware = int(std::max(1u, std::thread::hardware_concurrency()));
    const int cores = options.threads > 0 ? options.threads : hardware;
    const int jobs = std::clamp(options.jobs > 0 ? options.jobs : cores, 1,
                                std::max(1, std::min(cores, int(scenes.size()))));
    Context ctx{options, std::max(1, cores / jobs)};
    // Mesa reads LP_NUM_THREADS once, when the process's first context is made: set it before
    // any job starts, so that every rasterizer shares the jobs' division of the cores.
    setenv("LP_NUM_THREADS", std::to_string(ctx.threadsPerJob).c_str(), 1);
    fs::create_directories(options.outDir);

    std::vector<std::unique_ptr<SceneJob>> work;
    for (const fs::path& file : scenes) work.push_back(std::make_unique<SceneJob>(ctx, file));
    std::atomic<std::size_t> next{0};
    std::mutex mutex;
    int done = 0;
    {
        std::vector<std::jthread> workers;
        for (int j = 0; j < jobs; ++j)
            workers.emplace_back([&] {
                for (std::size_t k; (k = next++) < work.size();) {
                    work[k]->run();
                    const std::lock_guard lock(mutex);
                    ++done;
                    if (options.progress) options.progress(done, int(work.size()), work[k]->name());
                }
            });
    }

    for (auto& job : work) {
        for (Row& row : job->rows()) report.rows.push_back(std::move(row));
        for (GoldenCheck& g : job->goldens()) report.goldens.push_back(std::move(g));
        if (job->seconds() > report.slowestSeconds) {
            report.slowestSeconds = job->seconds();
            report.slowestScene = job->name();
        }
        if (report.environment.isa.empty()) report.environment.isa = job->isa();
        if (report.environment.embreeVersion.empty())
            report.environment.embreeVersion = job->embree();
        if (const auto& gl = job->glInfo(); gl && report.environment.glRenderer.empty()) {
            report.environment.glRenderer = gl->renderer;
            report.environment.mesaVersion = gl->mesaVersion;
            report.environment.llvmVersion = gl->llvmVersion;
        }
    }
    report.environment.cpu = cpuModel();
    report.environment.openImageIOVersion = OIIO_VERSION_STRING;
    report.totalSeconds = std::chrono::duration<double>(Clock::now() - start).count();
    report.cpuSeconds = processCpuSeconds() - cpuStart;
    return report;
}

}  // namespace stencilref::validate
