#pragma once
/// Keeping libpng's own prints off stderr while OpenImageIO reads or writes a PNG
/// (core/quiet_stderr.cpp). Built into the OpenImageIO plugin (core/oiio_module.cpp), the one
/// place where libpng runs under a handler that is not ours.

#include <filesystem>

namespace stencilref::detail {

/// Whether `path` starts with PNG's signature. Only then does libpng run: OpenImageIO's PNG
/// reader compares the signature before it creates libpng's state, whatever the file's name.
bool hasPngSignature(const std::filesystem::path& path);

/// While one exists (and `active`), stderr (file descriptor 2) goes to /dev/null.
///
/// libpng prints `libpng error: ...` on stderr for every fatal error of a PNG it reads or
/// writes: OpenImageIO's PNG plugin installs an error handler that records the message and
/// returns, and whenever a handler returns libpng prints through its default handler before it
/// gives up. Nothing in OpenImageIO's options or libpng's API reaches that print, and the
/// message it holds comes back through OpenImageIO's geterror() into our one error line anyway
/// (its warnings go to a handler that drops them). So, as the last resort, calls into
/// OpenImageIO on a PNG run with stderr pointed elsewhere. A count under a mutex lets calls on
/// several threads (validate's jobs) overlap: the first one in redirects, the last one out
/// restores. Only PNG calls do it; nothing of ours prints to stderr inside them.
class QuietStderr {
public:
    explicit QuietStderr(bool active);
    ~QuietStderr();
    QuietStderr(const QuietStderr&) = delete;
    QuietStderr& operator=(const QuietStderr&) = delete;

private:
    bool m_active;
};

}  // namespace stencilref::detail
