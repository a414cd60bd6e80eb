// `stencilref validate` (the suite and its report) and `stencilref merge` (shards into one
// report): thin layers over validate/validate.h and validate/report.h.

#include <charconv>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "cli/bundled.h"
#include "cli/commands.h"
#include "cli/progress.h"
#include "core/error.h"
#include "scenes/limits.h"
#include "validate/report.h"
#include "validate/validate.h"

namespace stencilref::cli {
namespace fs = std::filesystem;
namespace {

/// Parses "i/n" with 1 <= i <= n.
validate::Shard parseShard(const std::string& text) {
    validate::Shard shard;
    const std::size_t slash = text.find('/');
    const auto number = [](std::string_view s, int& out) {
        const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
        return ec == std::errc() && end == s.data() + s.size();
    };
    if (slash == std::string::npos ||
        !number(std::string_view(text).substr(0, slash), shard.index) ||
        !number(std::string_view(text).substr(slash + 1), shard.count) || shard.count < 1 ||
        shard.index < 1 || shard.index > shard.count)
        throw Error("--shard", fmt::format("expected i/n with 1 <= i <= n, got '{}'", text));
    return shard;
}

/// Prints one line per row that is not a pass, then the totals.
void printSummary(const validate::Report& report, const fs::path& out) {
    std::size_t counts[3] = {};
    for (const validate::Row& row : report.rows) {
        ++counts[int(row.status)];
        if (row.status == validate::RowStatus::Pass) continue;
        // Names and messages come from the scene files: escaped, so each row stays one line.
        fmt::print("{:5} {} [{}] {}: {}\n", validate::rowStatusName(row.status),
                   escapeControlCharacters(row.scene), row.set,
                   escapeControlCharacters(row.variant), escapeControlCharacters(row.message));
    }
    for (const validate::GoldenCheck& g : report.goldens)
        if (g.status != validate::RowStatus::Pass)
            fmt::print("{:5} golden {} [{}]: {}\n", validate::rowStatusName(g.status),
                       escapeControlCharacters(g.scene), g.set, escapeControlCharacters(g.message));
    fmt::print(
        "validate: {} rows: {} pass, {} fail, {} error; {:.1f} s (CPU {:.1f} s), slowest "
        "scene {} ({:.1f} s)\n",
        report.rows.size(), counts[0], counts[1], counts[2], report.totalSeconds, report.cpuSeconds,
        report.slowestScene, report.slowestSeconds);
    if (!report.goldens.empty()) {
        std::size_t exact = 0;
        for (const validate::GoldenCheck& g : report.goldens) exact += g.exact;
        fmt::print("validate: goldens checked: {} exact, {} tolerant\n", exact,
                   report.goldens.size() - exact);
    }
    if (report.goldensUpdated) fmt::print("validate: goldens updated\n");
    fmt::print("validate: report {}\n", (out / "index.html").string());
}

}  // namespace

CLI::App* addValidateCommand(CLI::App& app, ValidateOptions& o) {
    CLI::App* sub = app.add_subcommand(
        "validate",
        "Run the validation suite: for each scene, the ray-traced reference, the stencil\n"
        "rasterizer and each variant the scene's \"expect\" block names, compared against the\n"
        "reference and checked against the expectation; writes index.html, report.json,\n"
        "junit.xml and summary.md to --out. Exit 0 when every scene is as expected, 1 when\n"
        "one is not, 2 when one could not be run (the others still are).");
    sub->add_option("inputs", o.inputs, "Scene files and folders (a folder: its *.json files)")
        ->type_name("SCENE.json|DIR");
    sub->add_flag("--bundled", o.bundled,
                  "Also the scenes installed with stencilref (share/stencilref/scenes; "
                  "default: off)");
    sub->add_option("--out", o.out, "The report folder (created when missing)")
        ->required()
        ->type_name("DIR");
    sub->add_option("--jobs", o.jobs,
                    "Scenes in parallel; threads per job are the cores divided by the jobs "
                    "(0 = one job per core)")
        ->capture_default_str()
        ->check(integerIn(0, scenes::kMaxThreads));
    addThreadsOption(*sub, o.threads, "Cores to use in all, divided among the jobs");
    sub->add_option("--shard", o.shard,
                    "Run only shard i of n (1-based; round-robin over the scenes sorted by path); "
                    "`merge` joins the shards' reports (default: all)")
        ->type_name("i/n");
    sub->add_option("--spp", o.spp, "Samples per pixel of the references and the rasterizer")
        ->capture_default_str()
        ->check(integerIn(1, scenes::kMaxSpp));
    sub->add_option("--only", o.only, "Only the scenes whose name matches GLOB (default: all)")
        ->type_name("GLOB");
    sub->add_option("--test", o.testDir,
                    "Judge your own engine's images instead of the rasterizer's: <scene>.png or\n"
                    ".exr for the stencil technique, <scene>.<variant>.png for a variant "
                    "(default: none)")
        ->type_name("DIR")
        ->check(CLI::ExistingDirectory);
    sub->add_option("--timeout", o.timeout, "Seconds a scene may take; 0 = no limit")
        ->capture_default_str()
        ->check(numberIn(0.0, 1e6));
    sub->add_option("--goldens", o.goldens,
                    "The golden references' folder (default: goldens/ beside each scene)")
        ->type_name("DIR");
    CLI::Option* check = sub->add_flag(
        "--check-goldens", o.checkGoldens,
        "Compare each fresh reference with its golden: exactly where the CPU ISA and Embree\n"
        "version match the golden's, else within the thresholds (default: off)");
    sub->add_flag("--update-goldens", o.updateGoldens,
                  "Rewrite the goldens from the fresh references (default: off)")
        ->excludes(check);
    sub->add_option("--json", o.json,
                    "Also write report.json's text to FILE ('-' = stdout; default: none)")
        ->type_name("FILE");
    sub->add_flag("-q,--quiet", o.quiet, "No progress and no summary lines (default: off)");
    addMemoryLimitOption(*sub, o.memoryLimit);
    return sub;
}

int runValidate(const ValidateOptions& o) {
    if (o.inputs.empty() && !o.bundled)
        throw Error("validate", "expected scene files or folders, or --bundled; got neither");
    validate::SuiteOptions options;
    for (const std::string& input : o.inputs) options.inputs.emplace_back(input);
    if (o.bundled) options.inputs.push_back(bundledScenesDir());
    options.outDir = o.out;
    options.jobs = o.jobs;
    options.threads = o.threads;
    if (!o.shard.empty()) options.shard = parseShard(o.shard);
    options.spp = o.spp;
    options.only = o.only;
    options.testDir = o.testDir;
    options.timeoutSeconds = o.timeout;
    options.goldenDir = o.goldens;
    options.checkGoldens = o.checkGoldens;
    options.updateGoldens = o.updateGoldens;
    options.memoryLimit = o.memoryLimit;
    const bool quiet = o.quiet || o.json == "-";
    if (!quiet && stderrIsTerminal())
        options.progress = [](int done, int total, const std::string& scene) {
            fmt::print(stderr, "\rvalidate: {}/{} scenes ({})\x1b[K", done, total,
                       escapeControlCharacters(scene));
            if (done == total) fmt::print(stderr, "\r\x1b[K");
        };
    const validate::Report report = validate::runSuite(options);
    validate::writeReport(report, options.outDir);
    if (!o.json.empty()) writeTextOutput(o.json, validate::reportJson(report));
    if (!quiet) printSummary(report, options.outDir);
    return report.exitCode();
}

CLI::App* addMergeCommand(CLI::App& app, MergeOptions& o) {
    CLI::App* sub = app.add_subcommand(
        "merge",
        "Join the report folders of validate's shards (--shard i/n) into one report: refuses\n"
        "shards of different versions or settings, a scene in two shards, and a scene in none.");
    sub->add_option("shards", o.shards, "The shards' --out folders")
        ->required()
        ->check(CLI::ExistingDirectory)
        ->type_name("DIR");
    sub->add_option("--out", o.out, "The merged report's folder (created when missing)")
        ->required()
        ->type_name("DIR");
    sub->add_flag("-q,--quiet", o.quiet, "No summary lines (default: off)");
    return sub;
}

int runMerge(const MergeOptions& o) {
    std::vector<validate::Report> shards;
    for (const std::string& dir : o.shards)
        shards.push_back(validate::readReportJson(fs::path(dir) / "report.json"));
    const validate::Report merged = validate::mergeReports(shards);
    const fs::path out = o.out;
    fs::create_directories(out);
    // The rows' images live in each shard's folder under the same relative names.
    for (std::size_t k = 0; k < shards.size(); ++k)
        for (const validate::Row& row : shards[k].rows)
            for (const std::string* file :
                 {&row.images.reference, &row.images.test, &row.images.diff, &row.images.classes,
                  &row.images.referenceExr, &row.images.testExr}) {
                if (file->empty()) continue;
                const fs::path from = fs::path(o.shards[k]) / *file, to = out / *file;
                std::error_code ec;
                if (fs::exists(to, ec) && fs::equivalent(from, to, ec)) continue;
                fs::create_directories(to.parent_path());
                fs::copy_file(from, to, fs::copy_options::overwrite_existing);
            }
    validate::writeReport(merged, out);
    if (!o.quiet) printSummary(merged, out);
    return merged.exitCode();
}

}  // namespace stencilref::cli
