// The bundled scenes, found from the running executable's own path: the same relative path
// works installed (any prefix, the .deb's /usr) and in the build tree, and nothing of the build
// tree is compiled into the executable.

#include "cli/bundled.h"

#include <system_error>

#include "core/error.h"

#ifndef STENCILREF_BIN_TO_DATA
#error "STENCILREF_BIN_TO_DATA (the data folder relative to bin/) comes from the build"
#endif

namespace stencilref::cli {
namespace fs = std::filesystem;

fs::path bundledScenesDir() {
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    if (ec)
        throw Error("--bundled",
                    "cannot find the running executable (/proc/self/exe): " + ec.message());
    const fs::path scenes =
        (self.parent_path() / STENCILREF_BIN_TO_DATA / "scenes").lexically_normal();
    if (!fs::is_directory(scenes, ec))
        throw Error("--bundled", "expected the bundled scenes at " + scenes.string() +
                                     ", found no folder there");
    return scenes;
}

}  // namespace stencilref::cli
