// The suite runner: scenes in parallel jobs, each scene's references, variants and comparisons
// in order on one thread, its rows checked against the scene's expectations.

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include <OpenImageIO/oiioversion.h>
#include <fmt/format.h>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/atomic_file.h"
#include "core/deadline.h"
#include "core/error.h"
#include "core/image.h"
#include "core/tool.h"
#include "raster/raster.h"
#include "raytrace/raytrace.h"
#include "scenes/limits.h"
#include "validate/detail/goldens.h"
#include "validate/detail/job_pool.h"
#include "validate/detail/judge.h"
#include "validate/detail/machine.h"
#include "validate/expectations.h"
#include "validate/row_folders.h"
#include "validate/validate.h"

namespace stencilref::validate {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

/// What every scene job shares.
struct Context {
    const SuiteOptions& options;
    int threadsPerJob = 1;
    /// The goldens --update-goldens writes, one set each: staged as the scenes run, renamed
    /// into place at the end once no input of the run is one of them (pushed under the mutex).
    std::vector<std::unique_ptr<OutputSet>>* goldens = nullptr;
    std::mutex* goldensMutex = nullptr;
};

/// The settings of one expectation set's reference.
raytrace::TraceConfig referenceConfig(const Context& ctx, const ExpectationSet& set) {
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

compare::CompareConfig compareConfig(const Context& ctx, const ThresholdOverrides& t) {
    compare::CompareConfig config;
    if (t.fail) config.failThreshold = *t.fail;
    if (t.warn) config.warnThreshold = *t.warn;
    if (t.failPercent) config.failPercent = *t.failPercent;
    if (t.edgeRadius) config.edgeRadius = *t.edgeRadius;
    if (t.edgeBudget) config.edgeBudget = *t.edgeBudget;
    config.subpixelBits = ctx.options.subpixelBits;
    config.keepClassMap = true;
    config.threads = ctx.threadsPerJob;
    return config;
}

/// `path` relative to the folder `base` (both as the process sees them), or absolute when there
/// is no relative spelling.
std::string relativeTo(const fs::path& path, const fs::path& base) {
    std::error_code ec;
    fs::path relative = fs::relative(fs::absolute(path), fs::absolute(base), ec);
    if (ec || relative.empty()) relative = fs::absolute(path);
    return relative.generic_string();
}

/// Makes `dir` and its parents; throws stencilref::Error naming it (not a raw filesystem_error).
void makeFolder(const fs::path& dir) {
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec) throw Error(dir.string(), "cannot make the folder: " + ec.message());
}

/// One scene's work: load, references, variants, comparisons.
class SceneJob {
public:
    SceneJob(const Context& ctx, const fs::path& file, std::string folder)
        : m_ctx(ctx), m_file(file), m_name(file.stem().string()), m_folder(std::move(folder)) {}

    /// Runs the scene; every failure becomes an errored row.
    void run() {
        const auto start = Clock::now();
        // The limit is the scene's own, from its start: the scenes before it do not count.
        m_deadline = Deadline::after(m_ctx.options.timeoutSeconds);
        try {
            m_inputs.push_back(m_file);
            m_scene = std::make_unique<scenes::Scene>(
                scenes::loadScene(m_file, {m_ctx.options.memoryLimit}));
            m_inputs.insert(m_inputs.end(), m_scene->files.begin(), m_scene->files.end());
            checkTime();
            std::vector<ExpectationSet> sets = readExpectations(*m_scene);
            checkExpectations(sets, m_scene->path.string());
            if (sets.empty()) sets.push_back(defaultSet());
            for (std::size_t s = 0; s < sets.size(); ++s) runSet(int(s), sets[s]);
        } catch (const OverTimeError& e) {
            errorRow(e.message());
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
    std::vector<std::vector<ReproduceStep>>& steps() { return m_steps; }
    std::vector<GoldenCheck>& goldens() { return m_goldens; }
    const std::vector<fs::path>& inputs() const { return m_inputs; }
    const std::set<std::string>& testNames() const { return m_testNames; }
    int goldensWritten() const { return m_goldensWritten; }
    double seconds() const { return m_seconds; }
    const std::string& name() const { return m_name; }
    const std::string& isa() const { return m_isa; }
    const std::string& embree() const { return m_embree; }
    const std::optional<raster::GlInfo>& glInfo() const { return m_glInfo; }

private:
    static ExpectationSet defaultSet() {
        ExpectationSet set;
        VariantExpectation stencil;
        stencil.variant = raster::kStencilVariant;
        stencil.pass = true;
        set.expect.push_back(stencil);
        return set;
    }

    void checkTime() const { m_deadline.check(m_file.string()); }

    /// The folder of set `s`'s files, relative to the report folder.
    fs::path setDir(int s) const { return fs::path(m_folder) / std::to_string(s); }

    /// Writes `image` as `<stem>.exr` and `<stem>.png` in set `s`'s folder.
    std::pair<std::string, std::string> writePair(const Image& image, int s,
                                                  const std::string& stem) {
        const fs::path dir = setDir(s);
        makeFolder(m_ctx.options.outDir / dir);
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

    void runSet(int s, const ExpectationSet& set) {
        checkTime();
        const raytrace::TraceConfig traceConfig = referenceConfig(m_ctx, set);
        const Image reference = renderReference(traceConfig);
        const auto [refExr, refPng] = writePair(reference, s, "reference");
        goldenStep(s, reference);

        std::vector<VariantExpectation> variants = set.expect;
        if (std::none_of(variants.begin(), variants.end(),
                         [](const auto& v) { return v.variant == raster::kStencilVariant; }))
            variants.insert(variants.begin(), defaultSet().expect[0]);
        std::sort(variants.begin(), variants.end(),
                  [](const auto& a, const auto& b) { return a.variant < b.variant; });

        const std::string scene = sceneArgument();
        const std::vector<ReproduceStep> traceSteps = {
            MakeFolderStep{setDir(s).generic_string()},
            TraceStep{scene, refExr, traceConfig.spp, traceConfig.maxDepth}};
        for (const VariantExpectation& v : variants) {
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
            std::vector<ReproduceStep> steps = traceSteps;
            try {
                std::optional<Image> test = testImage(v.variant, set, row, steps);
                if (test)
                    compareRow(row, steps, reference, *test, set, v, s);
                else if (row.status != RowStatus::Skip)
                    continue;
            } catch (const OverTimeError&) {
                throw;
            } catch (const std::exception& e) {
                row.status = RowStatus::Error;
                row.message = e.what();
            }
            row.seconds = std::chrono::duration<double>(Clock::now() - start).count();
            m_rows.push_back(std::move(row));
            m_steps.push_back(std::move(steps));
        }
    }

    /// The image to judge: the rasterizer's, or the user's from testDir (nullopt: the user
    /// gave none for this variant, which is then left out; the stencil image is required).
    std::optional<Image> testImage(const std::string& variant, const ExpectationSet& set, Row& row,
                                   std::vector<ReproduceStep>& steps) {
        if (m_ctx.options.testDir.empty()) {
            raster::RasterConfig config;
            config.protections = *raster::protectionsFromName(variant);
            config.spp = m_ctx.options.spp;
            config.deadline = m_deadline;
            if (!m_rasterizer)
                m_rasterizer =
                    std::make_unique<raster::Rasterizer>(*m_scene, 0, m_ctx.options.memoryLimit);
            steps.push_back(RasterStep{sceneArgument(), variant, config.spp,
                                       (setDir(row.set) / (variant + ".exr")).generic_string()});
            return m_rasterizer->render(config);
        }
        const std::string stem =
            variant == raster::kStencilVariant ? m_name : m_name + "." + variant;
        for (const char* ext : {".exr", ".png"}) m_testNames.insert(stem + ext);
        for (const char* ext : {".exr", ".png"}) {
            const fs::path file = m_ctx.options.testDir / (stem + ext);
            std::error_code ec;
            const fs::file_status status = fs::status(file, ec);
            if (!fs::exists(status)) continue;
            // A FIFO or device would block or never end: only files are read.
            if (!fs::is_regular_file(status))
                throw Error(file.string(),
                            "is not a regular file (a folder, FIFO or device is not "
                            "read as an image under test)");
            m_inputs.push_back(file);
            m_testFile = file;
            steps.push_back(TestImageStep{relativeTo(file, m_ctx.options.outDir)});
            const ImageHeader header = readImageHeader(file, "the image under test");
            scenes::checkFrameMemory(header.width, header.height,
                                     std::uint64_t(std::max(header.channels, 4)) * sizeof(float),
                                     m_ctx.options.memoryLimit,
                                     "the image under test " + file.string());
            // Only the channels the comparison reads, as compare reads a file.
            return compare::readForComparison(file, compareConfig(m_ctx, set.thresholds),
                                              std::numeric_limits<int>::max(),
                                              "the image under test");
        }
        if (variant != raster::kStencilVariant) return std::nullopt;
        const Error missing(
            (m_ctx.options.testDir / (stem + ".png")).string(),
            "no image for the scene (expected " + stem + ".png or " + stem + ".exr)");
        if (!m_ctx.options.skipMissing) throw missing;
        row.status = RowStatus::Skip;
        row.expected = "pass";
        row.message = missing.what();
        return std::nullopt;
    }

    void compareRow(Row& row, std::vector<ReproduceStep>& steps, const Image& reference,
                    const Image& test, const ExpectationSet& set, const VariantExpectation& v,
                    int s) {
        const std::string stem = m_ctx.options.testDir.empty() ? v.variant : "test." + v.variant;
        const auto [testExr, testPng] = writePair(test, s, stem);
        row.images.test = testPng;
        row.images.testExr = testExr;

        compare::CompareConfig config = compareConfig(m_ctx, set.thresholds);
        config.referenceName = refName(s);
        // Messages name the user's own file, not the report's copy of it.
        config.testName = m_ctx.options.testDir.empty() ? testExr : m_testFile.string();
        config.deadline = m_deadline;
        const compare::CompareResult result = compare::compare(reference, test, config);
        checkTime();
        row.verdict = compare::statusName(result.status);
        row.reason = result.reason;
        row.metrics = detail::rowMetrics(result.metrics);
        row.classes = detail::classCounts(result, config, v);
        detail::judge(row, v, result, config);

        const fs::path dir = setDir(s);
        const fs::path diff = dir / (stem + ".diff.png"), classes = dir / (stem + ".classes.png");
        writeImage(compare::makeDiffMap(reference, test, config, kDiffScale),
                   m_ctx.options.outDir / diff);
        writeImage(compare::makeClassMap(reference, result), m_ctx.options.outDir / classes);
        row.images.diff = diff.generic_string();
        row.images.classes = classes.generic_string();
        row.images.diffScale = kDiffScale;
        // With --test the command compares the user's own file (the report's copy is not there
        // when the commands run in a folder beside the report).
        const std::string testArgument =
            m_ctx.options.testDir.empty() ? testExr : relativeTo(m_testFile, m_ctx.options.outDir);
        steps.push_back(CompareStep{refName(s), testArgument, config, diff.generic_string(),
                                    kDiffScale, classes.generic_string()});
    }

    /// The scene file as the row's commands name it: relative to the report folder, where the
    /// commands run.
    std::string sceneArgument() const { return relativeTo(m_file, m_ctx.options.outDir); }

    std::string refName(int s) const { return (setDir(s) / "reference.exr").generic_string(); }

    fs::path goldenPath(int s) const {
        const fs::path dir = m_ctx.options.goldenDir.empty() ? m_file.parent_path() / "goldens"
                                                             : m_ctx.options.goldenDir;
        return dir / fmt::format("{}.{}.exr", m_name, s);
    }

    /// Writes or checks set `s`'s golden, as the options ask.
    void goldenStep(int s, const Image& reference) {
        const fs::path path = goldenPath(s);
        if (m_ctx.options.updateGoldens) {
            makeFolder(path.parent_path());
            auto golden = std::make_unique<OutputSet>();
            for (const fs::path& input : m_inputs) golden->protectInput(input);
            golden->add(path);
            stageImage(*golden, reference, path);
            const std::lock_guard lock(*m_ctx.goldensMutex);
            m_ctx.goldens->push_back(std::move(golden));
            ++m_goldensWritten;
            return;
        }
        if (!m_ctx.options.checkGoldens) return;
        m_inputs.push_back(path);
        compare::CompareConfig config = compareConfig(m_ctx, {});
        const auto checkStart = Clock::now();
        GoldenCheck check = detail::checkGolden(path, reference, refName(s), config);
        check.seconds = std::chrono::duration<double>(Clock::now() - checkStart).count();
        check.scene = m_name;
        check.set = s;
        m_goldens.push_back(std::move(check));
    }

    void errorRow(const std::string& message) {
        Row row;
        row.scene = m_name;
        row.sceneFile = m_file.generic_string();
        row.variant = "-";
        row.status = RowStatus::Error;
        row.message = message;
        m_rows.push_back(std::move(row));
        m_steps.emplace_back();
    }

    static constexpr double kDiffScale = compare::kDefaultDiffScale;

    const Context& m_ctx;
    fs::path m_file;
    std::string m_name;
    std::string m_folder;
    Deadline m_deadline;
    std::unique_ptr<scenes::Scene> m_scene;
    std::unique_ptr<raytrace::Tracer> m_tracer;
    std::unique_ptr<raster::Rasterizer> m_rasterizer;
    std::optional<raster::GlInfo> m_glInfo;
    std::vector<Row> m_rows;
    std::vector<std::vector<ReproduceStep>> m_steps;
    std::vector<GoldenCheck> m_goldens;
    std::vector<fs::path> m_inputs;
    std::set<std::string> m_testNames;
    fs::path m_testFile;  ///< the user's image of the row being judged (testDir)
    int m_goldensWritten = 0;
    std::string m_isa, m_embree;
    double m_seconds = 0.0;
};

/// The files in the test folder that none of the suite's scenes could have used: named for no
/// row that ran, and for no scene that was left out (another shard's, or filtered by name).
std::vector<std::string> unusedTestFiles(const fs::path& testDir, const std::set<std::string>& used,
                                         const std::set<std::string>& leftOut) {
    std::vector<std::string> unused;
    std::error_code ec;
    for (const fs::directory_entry& entry : fs::directory_iterator(testDir, ec)) {
        if (!entry.is_regular_file(ec)) continue;
        const std::string name = entry.path().filename().string();
        if (used.count(name)) continue;
        // A left-out scene's images are <stem>.png|.exr and <stem>.<variant>.png|.exr; stems
        // may hold dots themselves.
        if (std::any_of(leftOut.begin(), leftOut.end(), [&](const std::string& stem) {
                return name.size() > stem.size() && name.compare(0, stem.size(), stem) == 0 &&
                       name[stem.size()] == '.';
            }))
            continue;
        unused.push_back(name);
    }
    std::sort(unused.begin(), unused.end());
    return unused;
}

}  // namespace

SuiteResult runSuite(const SuiteOptions& options) {
    const auto start = Clock::now();
    const auto startedAt = std::chrono::system_clock::now();
    const double cpuStart = detail::processCpuSeconds();
    const std::vector<fs::path> all =
        listScenes(options.inputs, options.recursive, {options.reportFolder, options.outDir});
    const std::map<fs::path, std::string> folders = rowFolders(all);
    std::vector<fs::path> scenes = options.shard ? shardScenes(all, *options.shard) : all;
    std::set<std::string> leftOut;
    for (const fs::path& p : all) leftOut.insert(p.stem().string());
    if (!options.names.empty()) {
        const bool anyInSuite = std::any_of(all.begin(), all.end(), [&](const fs::path& p) {
            return options.names.keeps(p.stem().string());
        });
        if (!anyInSuite)
            throw Error(options.names.exclude.empty() ? "--only"
                        : options.names.only.empty()  ? "--exclude"
                                                      : "--only, --exclude",
                        "the name filter keeps no scene (names are file stems: demo, not "
                        "demo.json)");
        std::erase_if(scenes,
                      [&](const fs::path& p) { return !options.names.keeps(p.stem().string()); });
    }

    // Scenes of one name in different folders would share a golden in one --goldens folder.
    if ((options.checkGoldens || options.updateGoldens) && !options.goldenDir.empty()) {
        std::map<std::string, fs::path> byName;
        for (const fs::path& p : all) {
            if (!options.names.keeps(p.stem().string())) continue;
            const auto [it, fresh] = byName.emplace(p.stem().string(), p);
            if (!fresh)
                throw Error(p.string(),
                            fmt::format("has the name of {}: both would use the goldens {} in "
                                        "--goldens {}; rename one, or leave out --goldens to "
                                        "keep each scene's goldens beside it",
                                        it->second.string(), p.stem().string() + ".<set>.exr",
                                        options.goldenDir.string()));
        }
    }

    SuiteResult result;
    Report& report = result.report;
    report.settings.toolVersion = toolVersion();
    report.settings.spp = options.spp;
    report.settings.testMode = !options.testDir.empty();
    if (options.shard)
        report.settings.shard = fmt::format("{}/{}", options.shard->index, options.shard->count);
    for (const fs::path& p : all) report.settings.scenes.push_back(p.generic_string());

    const int hardware = int(std::max(1u, std::thread::hardware_concurrency()));
    const int cores = options.threads > 0 ? options.threads : hardware;
    const int jobs = std::clamp(options.jobs > 0 ? options.jobs : cores, 1,
                                std::max(1, std::min(cores, int(scenes.size()))));
    std::vector<std::unique_ptr<OutputSet>> goldens;
    std::mutex goldensMutex;
    Context ctx{options, std::max(1, cores / jobs), &goldens, &goldensMutex};
    // Mesa reads LP_NUM_THREADS once, when the process's first context is made: set it before
    // any job starts, so that every rasterizer shares the jobs' division of the cores.
    setenv("LP_NUM_THREADS", std::to_string(ctx.threadsPerJob).c_str(), 1);

    std::vector<std::unique_ptr<SceneJob>> work;
    for (const fs::path& file : scenes)
        work.push_back(std::make_unique<SceneJob>(ctx, file, folders.at(file)));
    int done = 0;
    detail::runJobs(
        work.size(), jobs, [&](std::size_t k) { work[k]->run(); },
        [&](std::size_t k) {
            ++done;
            if (options.progress) options.progress(done, int(work.size()), work[k]->name());
        });

    std::set<std::string> testNames;
    for (auto& job : work) {
        leftOut.erase(job->name());
        for (Row& row : job->rows()) report.rows.push_back(std::move(row));
        for (auto& steps : job->steps()) result.steps.push_back(std::move(steps));
        for (GoldenCheck& g : job->goldens()) report.goldens.push_back(std::move(g));
        result.inputs.insert(result.inputs.end(), job->inputs().begin(), job->inputs().end());
        testNames.insert(job->testNames().begin(), job->testNames().end());
        result.goldensWritten += job->goldensWritten();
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
    if (options.updateGoldens) {
        // No golden may replace an input of the run (a link to a texture, say), nor any scene
        // of the suite: checked by device and inode before any golden is renamed into place.
        for (const auto& golden : goldens) {
            for (const fs::path& p : all) golden->protectInput(p);
            for (const fs::path& input : result.inputs) golden->protectInput(input);
        }
        for (const auto& golden : goldens) golden->commit();
    }
    // "Updated" only when something was written: a run whose scenes all failed updated nothing.
    report.goldensUpdated = options.updateGoldens && result.goldensWritten > 0;
    if (!options.testDir.empty())
        result.unusedTestFiles = unusedTestFiles(options.testDir, testNames, leftOut);
    report.environment.cpu = detail::cpuModel();
    report.environment.hostname = detail::hostName();
    report.startedAt = detail::utcTimestamp(startedAt);
    report.environment.openImageIOVersion = OIIO_VERSION_STRING;
    report.totalSeconds = std::chrono::duration<double>(Clock::now() - start).count();
    report.cpuSeconds = detail::processCpuSeconds() - cpuStart;
    return result;
}

}  // namespace stencilref::validate
