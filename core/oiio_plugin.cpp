// Finding and loading the OpenImageIO plugin (core/detail/oiio_plugin.h).

#include "core/detail/oiio_plugin.h"

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <string>
#include <vector>

#include <dlfcn.h>
#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/error.h"

namespace stencilref::detail {

namespace {

/// The Debian package of OpenImageIO's library, named when the module cannot be loaded because
/// a library it needs is missing.
constexpr const char* kOiioPackage = "libopenimageio2.4";

/// The folders to look in, in order: $STENCILREF_PLUGIN_DIR alone when it is set; otherwise the
/// folder STENCILREF_PLUGIN_RELATIVE_DIR from the running executable's (the build tree and an
/// install put the module at the same place relative to the executable), then the install's
/// STENCILREF_PLUGIN_INSTALL_DIR (for other programs that link the libraries).
std::vector<std::filesystem::path> pluginFolders() {
    if (const char* dir = std::getenv(kPluginDirVariable); dir && *dir) return {dir};
    std::vector<std::filesystem::path> folders;
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec)
        folders.push_back((exe.parent_path() / STENCILREF_PLUGIN_RELATIVE_DIR).lexically_normal());
    const std::filesystem::path installed = STENCILREF_PLUGIN_INSTALL_DIR;
    if (folders.empty() || folders.front() != installed) folders.push_back(installed);
    return folders;
}

const OiioPlugin& load() {
    std::vector<std::string> tried;
    std::string failure;
    for (const std::filesystem::path& folder : pluginFolders()) {
        const std::filesystem::path file = folder / kOiioPluginFile;
        tried.push_back(folder.string());
        std::error_code ec;
        if (!std::filesystem::exists(file, ec)) continue;
        void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
        if (!handle) {
            // The module is there, a library it needs is not (dlerror names it).
            throw Error(file.string(),
                        fmt::format("cannot load OpenImageIO (Debian package {}): {}", kOiioPackage,
                                    dlerror()));
        }
        using Entry = const OiioPlugin* (*)();
        const auto entry = reinterpret_cast<Entry>(dlsym(handle, kOiioPluginEntry));
        const OiioPlugin* plugin = entry ? entry() : nullptr;
        if (!plugin || plugin->version != kOiioPluginVersion)
            throw Error(file.string(), fmt::format("not a stencilref OpenImageIO plugin of "
                                                   "version {} (from another build?)",
                                                   kOiioPluginVersion));
        return *plugin;
    }
    throw Error(kOiioPluginFile,
                fmt::format("cannot find stencilref's OpenImageIO plugin (looked in {}; set {} "
                            "to its folder)",
                            fmt::join(tried, ", "), kPluginDirVariable));
}

}  // namespace

const OiioPlugin& oiioPlugin() {
    // Once per process; a failure throws, and the next call tries again.
    static std::mutex mutex;
    static const OiioPlugin* plugin = nullptr;
    const std::lock_guard lock(mutex);
    if (!plugin) plugin = &load();
    return *plugin;
}

}  // namespace stencilref::detail
