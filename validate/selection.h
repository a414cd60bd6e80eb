#pragma once
/// Which scene files a suite runs: the files and folders given, in path order, split into shards
/// and filtered by name globs.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace stencilref::validate {

/// The longest glob `--only` and `--exclude` accept, in bytes (a scene name is a file stem,
/// at most 255 bytes; a longer pattern is a mistake, not a need).
inline constexpr std::size_t kMaxGlobLength = 1024;

/// One shard of a suite: the i-th of n (1-based), round-robin over the scene list sorted by path.
struct Shard {
    int index = 1;
    int count = 1;
};

/// The scene files `inputs` name, sorted by path, before sharding and filtering: a file as it
/// is, a folder for the `*.json` files in it and, with `recursive`, in its subfolders. Throws
/// stencilref::Error for an input that is neither a file nor a folder, and when there are no
/// scene files at all (saying which subfolders were not searched). The folders `skip` (the
/// report being written and its partial copy) are not searched: a report inside a scene folder
/// holds report.json, which is no scene.
std::vector<std::filesystem::path> listScenes(const std::vector<std::filesystem::path>& inputs,
                                              bool recursive = false,
                                              const std::vector<std::filesystem::path>& skip = {});

/// The scenes of shard `shard` of `scenes` (sorted): every n-th, starting at the i-th.
std::vector<std::filesystem::path> shardScenes(const std::vector<std::filesystem::path>& scenes,
                                               const Shard& shard);

/// Whether `name` matches the glob `pattern` as the shell matches a file name (fnmatch(3)
/// without flags: `*`, `?`, `[abc]`, `[a-z]`, `[!a]`, `\` quoting). Linear in practice, never
/// recursive on the pattern's length; a pattern over kMaxGlobLength matches nothing.
bool globMatch(std::string_view pattern, std::string_view name);

/// Throws stencilref::Error naming `option` for a glob that is empty or over kMaxGlobLength.
void checkGlob(std::string_view option, std::string_view pattern);

/// Which scenes by name: those matching any of `only` (every scene when it is empty), less those
/// matching any of `exclude`.
struct NameFilter {
    std::vector<std::string> only;
    std::vector<std::string> exclude;

    bool empty() const { return only.empty() && exclude.empty(); }
    /// Whether the scene named `name` (its file's stem) is kept.
    bool keeps(std::string_view name) const;
};

}  // namespace stencilref::validate
