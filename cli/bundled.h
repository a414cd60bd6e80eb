#pragma once
/// Where the executable finds the scenes it ships with (`validate --bundled`).

#include <filesystem>

namespace stencilref::cli {

/// The bundled scenes' folder: `STENCILREF_BIN_TO_DATA/scenes` relative to the folder of the
/// running executable, i.e. <prefix>/share/stencilref/scenes once installed; in the build tree
/// a link to the source tree's scenes/ stands there (cmake/StencilrefInstall.cmake). Throws
/// stencilref::Error when the folder is missing.
std::filesystem::path bundledScenesDir();

}  // namespace stencilref::cli
