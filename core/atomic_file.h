#pragma once
/// Writing a file so that no reader ever sees half of it: the content goes to a temporary file
/// beside the target, which is renamed into place only once complete, and removed on failure.

#include <filesystem>
#include <functional>
#include <string_view>

namespace stencilref {

/// Calls `write(temporary)` to fill a temporary file in `path`'s folder (hidden, unique within
/// and across processes, ending in `path`'s extension so that format-by-extension writers work),
/// then renames it to `path`. If `write` throws or the rename fails, the temporary file is removed
/// and stencilref::Error (or what `write` threw) propagates; `path` is left as it was.
void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& temporary)>& write);

/// Writes `bytes` to `path` atomically (see writeAtomically). Throws stencilref::Error.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace stencilref
