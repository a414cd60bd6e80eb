// Keeping libpng's prints off stderr (core/detail/quiet_stderr.h).

#include "core/detail/quiet_stderr.h"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <mutex>

#include <fcntl.h>
#include <unistd.h>

#include "core/detail/png_file.h"

namespace stencilref::detail {

bool hasPngSignature(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    unsigned char bytes[kPngSignature.size()] = {};
    in.read(reinterpret_cast<char*>(bytes), sizeof bytes);
    return in.gcount() == sizeof bytes && isPngSignature(bytes);
}

namespace {

struct State {
    std::mutex mutex;
    int depth = 0;   ///< QuietStderr objects alive
    int saved = -1;  ///< the real stderr while depth > 0
};

State& state() {
    static State s;
    return s;
}

}  // namespace

QuietStderr::QuietStderr(bool active) : m_active(active) {
    if (!m_active) return;
    const std::lock_guard lock(state().mutex);
    if (state().depth++ > 0) return;
    std::fflush(stderr);
    state().saved = ::fcntl(STDERR_FILENO, F_DUPFD_CLOEXEC, 0);
    const int null = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
    if (state().saved >= 0 && null >= 0) ::dup2(null, STDERR_FILENO);
    if (null >= 0) ::close(null);
}
QuietStderr::~QuietStderr() {
    if (!m_active) return;
    const std::lock_guard lock(state().mutex);
    if (--state().depth > 0) return;
    std::fflush(stderr);
    if (state().saved >= 0) {
        ::dup2(state().saved, STDERR_FILENO);
        ::close(state().saved);
    }
    state().saved = -1;
}

}  // namespace stencilref::detail
