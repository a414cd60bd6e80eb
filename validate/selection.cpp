// The scene list: folders expanded, sorted, sharded round-robin, filtered by fnmatch(3) globs.

#include "validate/selection.h"

#include <fnmatch.h>

#include <algorithm>
#include <set>

#include <fmt/format.h>

#include "core/error.h"

namespace stencilref::validate {
namespace fs = std::filesystem;

std::vector<fs::path> listScenes(const std::vector<fs::path>& inputs, bool recursive,
                                 const std::vector<fs::path>& skip) {
    const auto skipped = [&](const fs::path& dir) {
        return std::any_of(skip.begin(), skip.end(), [&](const fs::path& s) {
            std::error_code ec;
            return !s.empty() && fs::equivalent(dir, s, ec);
        });
    };
    std::set<fs::path> scenes;
    std::vector<std::string> unsearched;
    const auto take = [&](const fs::directory_entry& entry) {
        std::error_code ec;
        if (entry.is_regular_file(ec) && entry.path().extension() == ".json")
            scenes.insert(entry.path().lexically_normal());
    };
    for (const fs::path& input : inputs) {
        std::error_code ec;
        const fs::file_status status = fs::status(input, ec);
        if (fs::is_directory(status)) {
            if (recursive) {
                // Links to folders are not followed: a link loop must not make the list endless.
                fs::recursive_directory_iterator it(
                    input, fs::directory_options::skip_permission_denied, ec);
                if (ec) throw Error(input.string(), "cannot list the folder: " + ec.message());
                for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
                    if (it->is_directory(ec) && skipped(it->path())) {
                        it.disable_recursion_pending();
                        continue;
                    }
                    take(*it);
                }
                if (ec) throw Error(input.string(), "cannot list the folder: " + ec.message());
            } else {
                fs::directory_iterator it(input, ec);
                if (ec) throw Error(input.string(), "cannot list the folder: " + ec.message());
                for (const fs::directory_entry& entry : it) {
                    take(entry);
                    if (entry.is_directory(ec)) unsearched.push_back(entry.path().string());
                }
            }
        } else if (fs::is_regular_file(status)) {
            scenes.insert(input.lexically_normal());
        } else {
            throw Error(input.string(), fs::exists(status) ? "neither a scene file nor a folder"
                                                           : "no such file or folder");
        }
    }
    if (scenes.empty()) {
        std::sort(unsearched.begin(), unsearched.end());
        // The input, where there is one, so that a folder named like a scene is named.
        throw Error(inputs.size() == 1 ? inputs.front().string() : std::string("validate"),
                    unsearched.empty()
                        ? std::string("no scene files (*.json) in the inputs given")
                        : fmt::format("no scene files (*.json) in the inputs given; subfolders "
                                      "are not searched without --recursive ({}{})",
                                      unsearched.front(), unsearched.size() > 1 ? ", ..." : ""));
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
    if (pattern.size() > kMaxGlobLength) return false;
    // fnmatch takes C strings: a NUL inside either would cut it short, so it matches nothing.
    if (pattern.find('\0') != std::string_view::npos || name.find('\0') != std::string_view::npos)
        return false;
    return ::fnmatch(std::string(pattern).c_str(), std::string(name).c_str(), 0) == 0;
}

void checkGlob(std::string_view option, std::string_view pattern) {
    if (pattern.empty())
        throw Error(std::string(option), "a glob is empty (it would match no scene name)");
    if (pattern.size() > kMaxGlobLength)
        throw Error(std::string(option),
                    fmt::format("a glob is {} bytes long, over the limit of {}", pattern.size(),
                                kMaxGlobLength));
}

bool NameFilter::keeps(std::string_view name) const {
    const auto matches = [&](const std::string& glob) { return globMatch(glob, name); };
    if (!only.empty() && std::none_of(only.begin(), only.end(), matches)) return false;
    return std::none_of(exclude.begin(), exclude.end(), matches);
}

}  // namespace stencilref::validate
