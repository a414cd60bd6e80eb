#pragma once
/// The validation suite: for every scene file, the ray-traced reference of each expectation set,
/// the stencil rasterizer's variants that the scene's `expect` block names (or a user's own
/// images with `test`), each compared against the reference, and the outcome checked against
/// the expectation. `stencilref validate` is a thin layer over runSuite, ReportFolder and
/// writeReport.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scenes/limits.h"
#include "validate/report.h"
#include "validate/reproduce.h"
#include "validate/selection.h"

namespace stencilref::validate {

/// How to run the suite.
struct SuiteOptions {
    /// Scene files and folders (a folder stands for the `*.json` files in it).
    std::vector<std::filesystem::path> inputs;
    /// Whether a folder also stands for the scene files in its subfolders.
    bool recursive = false;
    /// The folder the rows' files are written into (ReportFolder::partial()); it exists. The
    /// report's paths are relative to it, and the scene paths in the commands climb out of it
    /// as they would from the report folder beside it.
    std::filesystem::path outDir;
    /// The report folder outDir will replace (--out): with outDir, not searched for scenes.
    std::filesystem::path reportFolder;
    /// Scenes run in parallel; 0 = as many as there are cores. Threads per job are the cores
    /// divided by the jobs, so that jobs × threads never exceed the cores.
    int jobs = 1;
    /// Cores to use in all; 0 = every core of the machine.
    int threads = 0;
    std::optional<Shard> shard;
    /// Samples per pixel of the references and the rasterizer.
    int spp = 1;
    /// The coarsest sub-pixel precision the images under test may have
    /// (compare::CompareConfig::subpixelBits); nullopt: each image's declared precision, else
    /// compare::kDefaultSubpixelBits.
    std::optional<int> subpixelBits;
    /// Which scenes by name (file stem). A filter that keeps no scene is an error.
    NameFilter names;
    /// A user's images instead of the rasterizer's: `<scene>.png|.exr` for the stencil variant,
    /// `<scene>.<variant>.png|.exr` for another; variants without an image are left out.
    std::filesystem::path testDir;
    /// With testDir: a scene without a stencil image is a skipped row (RowStatus::Skip) instead
    /// of an errored one.
    bool skipMissing = false;
    /// Seconds each scene may take, from its start; 0 = no limit. A scene over it becomes an
    /// errored row.
    double timeoutSeconds = 0.0;
    /// The folder of the golden references; empty: `goldens/` beside each scene file.
    std::filesystem::path goldenDir;
    bool checkGoldens = false;   ///< compare each fresh reference against its golden
    bool updateGoldens = false;  ///< rewrite the goldens from the fresh references
    /// Each scene's memory limit: its meshes and textures, each frame and each image under test
    /// (scenes/limits.h).
    std::uint64_t memoryLimit = scenes::defaultMemoryLimit();
    /// Called after each scene with the scenes done and the total, never concurrently.
    std::function<void(int done, int total, const std::string& scene)> progress;
};

/// What a run gives besides its report.
struct SuiteResult {
    Report report;
    /// How to reproduce each row, aligned with report.rows (Row::commands is left empty: the
    /// caller renders the steps).
    std::vector<std::vector<ReproduceStep>> steps;
    /// Every file the run read (scenes, their textures and meshes, images under test, goldens):
    /// outputs must not replace any of them.
    std::vector<std::filesystem::path> inputs;
    /// Files in the test folder that no row used, by name (`--test`), sorted.
    std::vector<std::string> unusedTestFiles;
    /// Goldens written (`updateGoldens`).
    int goldensWritten = 0;
};

/// Runs the suite; writes the images and EXRs of each row into options.outDir (not the report
/// files: writeReport). A scene that cannot be loaded or rendered becomes an errored row and the
/// others go on. Throws stencilref::Error only for bad options (no scenes, a name filter that
/// keeps none).
SuiteResult runSuite(const SuiteOptions& options);

}  // namespace stencilref::validate
