#pragma once
/// The subcommands of the `stencilref` executable (docs/cli.md). Each has an options struct, an
/// add*Command that registers it and its options on CLI11 (binding them to the struct), and a
/// run* function that does the work once parsing succeeded. run* returns the exit code (0
/// success, 1 a comparison failed or a scene was not as expected) and throws stencilref::Error
/// for trouble (main prints it and exits 2).

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "compare/compare.h"
#include "raster/raster.h"
#include "raytrace/raytrace.h"

namespace stencilref::cli {

/// What a subcommand's parse produced: the CLI11 subcommand and how to run it.
struct Command {
    CLI::App* app = nullptr;   ///< the subcommand; run it when it was parsed
    std::function<int()> run;  ///< does the work and returns the exit code
};

/// `stencilref info SCENE [--json FILE]`.
struct InfoOptions {
    std::string scene;  ///< the scene file
    std::string json;   ///< where to write the description as JSON ("-" = stdout), or empty
    std::uint64_t memoryLimit = 0;  ///< --memory-limit, in bytes
};

/// Registers `info` on `app`, its options bound to `options`; returns the subcommand.
CLI::App* addInfoCommand(CLI::App& app, InfoOptions& options);
/// Prints what the scene holds (unless the JSON goes to stdout) and writes the JSON; returns 0.
int runInfo(const InfoOptions& options);

/// `stencilref export SCENE -o FILE.gltf|.glb|.obj`.
struct ExportOptions {
    std::string scene;              ///< the scene file
    std::string output;             ///< the export; its extension picks the format
    std::uint64_t memoryLimit = 0;  ///< --memory-limit, in bytes
};

/// Registers `export` on `app`, its options bound to `options`; returns the subcommand.
CLI::App* addExportCommand(CLI::App& app, ExportOptions& options);
/// Writes the export and prints one line of what it holds; returns 0.
int runExport(const ExportOptions& options);

/// `stencilref trace SCENE -o FILE [...]`.
struct TraceOptions {
    std::string scene;             ///< the scene file
    std::string output;            ///< the image, .exr (every AOV) or .png
    std::string png;               ///< also an sRGB PNG of the colour here, or empty
    std::string json;              ///< where to write the figures as JSON ("-" = stdout), or empty
    bool quiet = false;            ///< no summary line
    raytrace::TraceConfig config;  ///< --spp, --max-depth, --threads, --layers, --virtual
};

/// Registers `trace` on `app`, its options bound to `options`; returns the subcommand.
CLI::App* addTraceCommand(CLI::App& app, TraceOptions& options);
/// Ray traces the scene, writes the images, prints a summary line (unless the JSON goes to
/// stdout) and writes the JSON; returns 0.
int runTrace(const TraceOptions& options);

/// `stencilref raster SCENE -o FILE [...]`.
struct RasterOptions {
    std::string scene;   ///< the scene file
    std::string output;  ///< the image, .exr (every AOV) or .png
    std::string png;     ///< also an sRGB PNG of the colour here, or empty
    std::string variant = raster::kStencilVariant;  ///< raster::kStencilVariant or kNaiveVariant
    /// Per row of raster::protectionTable(), in its order: whether its --no-... toggle was given.
    std::array<bool, raster::kProtectionCount> off{};
    int spp = 1;                    ///< samples per pixel
    int subpixelBits = 0;           ///< emulated sub-pixel bits, 0 = llvmpipe's own
    int threads = 0;                ///< llvmpipe threads, 0 = one per core
    std::string json;               ///< where to write the result as JSON ("-" = stdout), or empty
    bool quiet = false;             ///< no summary line
    std::string dumpPasses;         ///< a folder for the PNGs of every pass, or empty
    std::uint64_t memoryLimit = 0;  ///< --memory-limit, in bytes
};

/// Registers `raster` on `app`, its options bound to `options`; returns the subcommand.
CLI::App* addRasterCommand(CLI::App& app, RasterOptions& options);
/// Rasterizes the scene, writes the images, prints a summary line (unless the JSON goes to
/// stdout) and writes the JSON; returns 0.
int runRaster(const RasterOptions& options);

/// `stencilref validate SCENE|DIR ... | --bundled --out DIR [...]`.
struct ValidateOptions {
    std::vector<std::string> inputs;   ///< scene files and folders
    bool recursive = false;            ///< folders include their subfolders
    bool bundled = false;              ///< also the bundled scenes (cli/bundled.h)
    std::string out;                   ///< the report folder
    int jobs = 0;                      ///< scenes in parallel, 0 = one per core
    int threads = 0;                   ///< cores in all, 0 = every core
    std::optional<std::string> shard;  ///< "i/n"; unset without --shard (an empty one is an error)
    int spp = 1;
    std::string subpixelBits;          ///< --subpixel-bits, or empty: each image's declared
    std::vector<std::string> only;     ///< globs over scene names; empty: all
    std::vector<std::string> exclude;  ///< globs over scene names left out
    std::string testDir;               ///< the user's images, or empty
    std::string missing = "error";     ///< a scene without a --test image: "error" or "skip"
    double timeout = 0.0;              ///< seconds per scene, 0 = none
    std::string goldens;  ///< the goldens' folder, or empty (goldens/ beside each scene)
    bool checkGoldens = false;
    bool updateGoldens = false;
    std::string json;  ///< also report.json's text here ("-" = stdout), or empty
    bool quiet = false;
    std::uint64_t memoryLimit = 0;  ///< --memory-limit, in bytes
};

/// Registers `validate` on `app`, its options bound to `options`; returns the subcommand.
CLI::App* addValidateCommand(CLI::App& app, ValidateOptions& options);
/// Runs the suite, writes the report and prints a summary; returns the report's exit code.
int runValidate(const ValidateOptions& options);

/// `stencilref merge DIR ... --out DIR`.
struct MergeOptions {
    std::vector<std::string> shards;  ///< the shards' report folders
    std::string out;                  ///< the merged report's folder
    bool quiet = false;
};

/// Registers `merge` on `app`, its options bound to `options`; returns the subcommand.
CLI::App* addMergeCommand(CLI::App& app, MergeOptions& options);
/// Joins the shards' reports and images into `out`; returns the merged report's exit code.
int runMerge(const MergeOptions& options);

/// `stencilref compare REF TEST [...]`: the comparison and its diagnosis (docs/compare.md).
struct CompareOptions {
    std::string reference;  ///< the reference image, EXR (with AOVs) or PNG
    std::string test;       ///< the image under test
    std::string json;       ///< where to write the result as JSON ("-" = stdout), or empty
    std::string diffMap;    ///< the diff map PNG, or empty
    double diffScale = compare::kDefaultDiffScale;
    std::string classMap;                          ///< the class map PNG, or empty
    double fail = compare::kDefaultFailThreshold;  ///< 1/255 units
    double warn = compare::kDefaultWarnThreshold;  ///< 1/255 units
    /// `--fail-percent` as given, empty when not (its default depends on the diagnosis; CLI11
    /// has no optional values).
    std::string failPercentText;
    int edgeRadius = compare::kDefaultEdgeRadius;
    double edgeBudget = compare::kDefaultEdgeBudget;
    /// `--subpixel-bits` as given, empty when not (compare::CompareConfig holds the default).
    std::string subpixelBitsText;
    std::string channels;  ///< AOV channels to compare, "name[:tolerance],..."
    std::string space = "srgb";
    bool perceptual = false;
    bool warnAsError = false;
    bool force = false;
    bool quiet = false;
    int threads = 0;
};

/// Registers `compare` on `app`, its options bound to `options`; returns the subcommand.
CLI::App* addCompareCommand(CLI::App& app, CompareOptions& options);
/// Compares, writes the maps and the JSON, prints the report and the verdict line; returns
/// the verdict's exit code.
int runCompare(const CompareOptions& options);

/// `bench trace`, registered on the `bench` subcommand; returns it and how to run it.
Command addBenchTraceCommand(CLI::App& bench);
/// `bench raster`, registered on the `bench` subcommand; returns it and how to run it.
Command addBenchRasterCommand(CLI::App& bench);
/// `bench compare`: our compare against idiff, whole processes (cli/bench_compare.cpp).
Command addBenchCompareCommand(CLI::App& bench);

/// Writes `text` to `path` through a temporary file renamed into place; "-" is stdout.
void writeTextOutput(const std::string& path, const std::string& text);

/// A CLI11 validator accepting only paths ending in one of `allowed` (".exr", ...; any case).
CLI::Validator extensionIn(std::vector<std::string> allowed, const std::string& description);

/// A CLI11 check that the value is a whole integer in lo..hi. Its message quotes the value as
/// written and the range exactly: `expected an integer in 1..4096, got '1.5'`.
CLI::Validator integerIn(long long lo, long long hi);

/// A CLI11 check that the value is a finite number in [lo, hi] (hi may be infinite: "at least
/// lo"); `positive` makes lo exclusive. NaN and infinities are refused. Its message quotes the
/// value as written and the bounds in their shortest exact form (formatNumber), never rounded:
/// `expected a number in [0, 100], got '100.0000001'`.
CLI::Validator numberIn(double lo, double hi, bool positive = false);

/// Adds `--threads` to `sub` with the one range every subcommand takes (0..scenes::kMaxThreads,
/// 0 = every core), `what` saying what the threads are.
CLI::Option* addThreadsOption(CLI::App& sub, int& threads, const std::string& what);

/// Adds `--memory-limit SIZE` to `sub` (bytes, or a number with K, M, G or T: binary units),
/// writing the bytes into `limit`; its default is scenes::defaultMemoryLimit().
CLI::Option* addMemoryLimitOption(CLI::App& sub, std::uint64_t& limit);

/// Whether stderr is a terminal (progress is shown only then).
bool stderrIsTerminal();

/// The median of `values` (the mean of the middle two for an even count); 0 when empty.
/// Benchmarks report medians: these machines are shared and noisy.
double median(std::vector<double> values);

}  // namespace stencilref::cli
