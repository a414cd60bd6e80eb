#pragma once
/// The validation suite: for every scene file, the ray-traced reference of each expectation set,
/// the stencil rasterizer's variants that the scene's `expect` block names (or a user's own
/// images with `test`), each compared against the reference, and the outcome checked against
/// the expectation. `stencilref validate` is a thin layer over runSuite and writeReport.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "scenes/limits.h"
#include "validate/report.h"

namespace stencilref::validate {

/// One shard of a suite: the i-th of n (1-based), round-robin over the scene list sorted by path.
struct Shard {
    int index = 1;
    int count = 1;
};

/// How to run the suite.
struct SuiteOptions {
    /// Scene files and folders (a folder stands for the `*.json` files directly in it).
    std::vector<std::filesystem::path> inputs;
    /// The report folder; created when missing.
    std::filesystem::path outDir;
    /// Scenes run in parallel; 0 = as many as there are cores. Threads per job are the cores
    /// divided by the jobs, so that jobs × threads never exceed the cores.
    int jobs = 1;
    /// Cores to use in all; 0 = every core of the machine.
    int threads = 0;
    std::optional<Shard> shard;
    /// Samples per pixel of the references and the rasterizer.
    int spp = 1;
    /// Only the scenes whose name (file stem) matches this glob (`*`, `?`, `[...]`).
    std::string only;
    /// A user's images instead of the rasterizer's: `<scene>.png|.exr` for the stencil variant,
    /// `<scene>.<variant>.png|.exr` for another; variants without an image are left out.
    std::filesystem::path testDir;
    /// Seconds a scene may take; 0 = no limit. A scene over it becomes an errored row.
    double timeoutSeconds = 0.0;
    /// The folder of the golden references; empty: `goldens/` beside each scene file.
    std::filesystem::path goldenDir;
    bool checkGoldens = false;   ///< compare each fresh reference against its golden
    bool updateGoldens = false;  ///< rewrite the goldens from the fresh references
    /// Each scene's memory limit: its meshes and textures, and each frame (scenes/limits.h).
    std::uint64_t memoryLimit = scenes::defaultMemoryLimit();
    /// Called after each scene with the scenes done and the total, never concurrently.
    std::function<void(int done, int total, const std::string& scene)> progress;
};

/// The scene files `inputs` name, sorted by path, before sharding and `only`. Throws
/// stencilref::Error for an input that is neither a file nor a folder.
std::vector<std::filesystem::path> listScenes(const std::vector<std::filesystem::path>& inputs);

/// The scenes of shard `shard` of `scenes` (sorted): every n-th, starting at the i-th.
std::vector<std::filesystem::path> shardScenes(const std::vector<std::filesystem::path>& scenes,
                                               const Shard& shard);

/// Whether `name` matches the glob `pattern` (`*`, `?`, `[abc]`, `[a-z]`, `[!a]`).
bool globMatch(std::string_view pattern, std::string_view name);

/// Runs the suite and returns its report; writes the images and EXRs of each row into
/// options.outDir (not the report files: writeReport). A scene that cannot be loaded or
/// rendered becomes an errored row and the others go on. Throws stencilref::Error only for bad
/// options (no scenes, an output folder that cannot be made).
Report runSuite(const SuiteOptions& options);

}  // namespace stencilref::validate
