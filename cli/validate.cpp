// `stencilref validate` (the suite and its report) and `stencilref merge` (shards into one
// report): thin layers over validate/validate.h and validate/report.h.

#include <charconv>
#include <cstdio>
#include <filesystem>

#include <fmt/format.h>

#include "cli/bundled.h"
#include "cli/commands.h"
#include "cli/outputs.h"
#include "cli/progress.h"
#include "cli/reproduce.h"
#include "compare/compare.h"
#include "core/error.h"
#include "scenes/limits.h"
#include "validate/merge_files.h"
#include "validate/report.h"
#include "validate/report_folder.h"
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

/// Whether `path` is the folder `dir` or lies below it, both resolved as far as they exist.
bool isInside(const fs::path& path, const fs::path& dir) {
    std::error_code ec;
    const fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
    const fs::path d = fs::weakly_canonical(fs::absolute(dir), ec);
    const fs::path relative = p.lexically_relative(d);
    return !relative.empty() && *relative.begin() != "..";
}

/// Prints one line per row that is not a pass, then the totals.
void printSummary(const validate::Report& report, const fs::path& out) {
    std::size_t counts[4] = {};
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
        "validate: {} {}: {} pass, {} fail, {} error{}; {:.1f} s (CPU {:.1f} s), slowest "
        "scene {} ({:.1f} s)\n",
        report.rows.size(), report.rows.size() == 1 ? "row" : "rows",
        counts[int(validate::RowStatus::Pass)], counts[int(validate::RowStatus::Fail)],
        counts[int(validate::RowStatus::Error)],
        counts[int(validate::RowStatus::Skip)] == 0
            ? std::string()
            : fmt::format(", {} skipped", counts[int(validate::RowStatus::Skip)]),
        report.totalSeconds, report.cpuSeconds, escapeControlCharacters(report.slowestScene),
        report.slowestSeconds);
    if (!report.goldens.empty()) {
        // A check that errored (an unreadable golden) was neither exact nor tolerant.
        std::size_t exact = 0, errors = 0;
        for (const validate::GoldenCheck& g : report.goldens) {
            errors += g.status == validate::RowStatus::Error;
            exact += g.exact && g.status != validate::RowStatus::Error;
        }
        fmt::print("validate: goldens checked: {} exact, {} tolerant, {} error\n", exact,
                   report.goldens.size() - exact - errors, errors);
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
    sub->add_flag("-r,--recursive", o.recursive,
                  "A folder also stands for the scene files in its subfolders (default: off)");
    sub->add_flag("--bundled", o.bundled,
                  "Also the scenes installed with stencilref (share/stencilref/scenes; "
                  "default: off)");
    sub->add_option("--out", o.out,
                    "The report folder: new, empty or an earlier report, which the run replaces\n"
                    "whole once the new report is complete (created when missing)")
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
    sub->add_option("--subpixel-bits", o.subpixelBits,
                    fmt::format("The coarsest sub-pixel precision the images under test may have "
                                "(see compare --subpixel-bits; default: each image's declared "
                                "stencilref:subpixelBits, else {}, GL's minimum)",
                                compare::kDefaultSubpixelBits))
        ->type_name("N")
        ->check(integerIn(0, compare::kMaxSubpixelBits));
    sub->add_option("--only", o.only,
                    "Only the scenes whose name (file stem) matches one of the GLOBs, as the\n"
                    "shell matches file names; an --only that keeps no scene is an error "
                    "(default: all)")
        ->type_name("GLOB")
        ->expected(1)
        ->take_all();
    sub->add_option("--exclude", o.exclude,
                    "Leave out the scenes whose name matches one of the GLOBs (default: none)")
        ->type_name("GLOB")
        ->expected(1)
        ->take_all();
    sub->add_option("--test", o.testDir,
                    "Judge your own engine's images instead of the rasterizer's: <scene>.png or\n"
                    ".exr for the stencil technique, <scene>.<variant>.png for a variant "
                    "(default: none)")
        ->type_name("DIR")
        ->check(CLI::ExistingDirectory);
    sub->add_option("--missing", o.missing,
                    "With --test: a scene without an image is an error (error), or a skipped row\n"
                    "that JUnit marks skipped and that does not fail the run (skip)")
        ->capture_default_str()
        ->check(CLI::IsMember({"error", "skip"}));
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
    options.recursive = o.recursive;
    if (o.bundled) options.inputs.push_back(bundledScenesDir());
    options.jobs = o.jobs;
    options.threads = o.threads;
    if (o.shard) options.shard = parseShard(*o.shard);
    options.spp = o.spp;
    if (!o.subpixelBits.empty()) options.subpixelBits = std::stoi(o.subpixelBits);
    for (const std::string& glob : o.only) validate::checkGlob("--only", glob);
    for (const std::string& glob : o.exclude) validate::checkGlob("--exclude", glob);
    options.names.only = o.only;
    options.names.exclude = o.exclude;
    options.testDir = o.testDir;
    options.skipMissing = o.missing == "skip";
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

    // The report is built beside --out and replaces it whole at the end; every input the run
    // reads must lie outside it, and --json must be none of them.
    validate::ReportFolder folder(o.out);
    for (const fs::path& input : options.inputs) folder.protectInput(input);
    if (!options.testDir.empty()) folder.protectInput(options.testDir);
    if (!options.goldenDir.empty()) folder.protectInput(options.goldenDir);
    RunOutputs jsonOutput;
    if (!o.json.empty()) {
        // The report folder is replaced whole: a file inside it would be lost with the old one.
        if (o.json != "-" && isInside(o.json, o.out))
            throw Error(o.json, fmt::format("is inside the report folder {}, which the run "
                                            "replaces whole; report.json there holds the same text",
                                            o.out));
        jsonOutput.protect(validate::listScenes(options.inputs, options.recursive,
                                                {fs::path(o.out), folder.partial()}));
        jsonOutput.addText(o.json);
    }
    options.outDir = folder.partial();
    options.reportFolder = o.out;

    validate::SuiteResult result;
    try {
        result = validate::runSuite(options);
        for (const fs::path& input : result.inputs) {
            folder.protectInput(input);
            jsonOutput.protect(input);
        }
        for (std::size_t k = 0; k < result.report.rows.size(); ++k)
            result.report.rows[k].commands = renderCommands(result.steps[k]);
        validate::writeReport(result.report, folder.partial());
        // --json first: a run whose --json cannot be written (a full disk, /dev/full) fails with
        // the old report in place, as a run that fails anywhere else does.
        jsonOutput.stageText(o.json, validate::reportJson(result.report));
        jsonOutput.commit();
        folder.commit();
    } catch (const Error& e) {
        throw folder.located(e);
    }
    const validate::Report& report = result.report;
    for (const std::string& name : result.unusedTestFiles)
        fmt::print(stderr,
                   "stencilref: warning: {}: matches no scene of the suite (expected "
                   "<scene>.png|.exr or <scene>.<variant>.png|.exr)\n",
                   escapeControlCharacters((options.testDir / name).string()));
    if (!quiet) printSummary(report, folder.out());
    if (o.updateGoldens && result.goldensWritten == 0) {
        fmt::print(stderr,
                   "stencilref: error: --update-goldens: no golden was written (no scene "
                   "rendered its reference)\n");
        return 2;
    }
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
    validate::ReportFolder folder(o.out);
    std::vector<fs::path> dirs;
    std::vector<validate::Report> shards;
    for (const std::string& dir : o.shards) {
        folder.protectInput(dir);
        // A shard is a report its next run replaces whole, the merged report inside it too.
        if (isInside(o.out, dir))
            throw Error(o.out, fmt::format("is inside the shard {}, which its next run replaces "
                                           "whole: choose a folder outside the shards",
                                           dir));
        dirs.emplace_back(dir);
        shards.push_back(validate::readShardReport(dir));
    }
    const validate::Report merged = validate::mergeReports(shards);
    try {
        validate::copyShardFiles(shards, dirs, folder.partial());
        validate::writeReport(merged, folder.partial());
        folder.commit();
    } catch (const Error& e) {
        throw folder.located(e);
    }
    if (!o.quiet) printSummary(merged, folder.out());
    return merged.exitCode();
}

}  // namespace stencilref::cli
