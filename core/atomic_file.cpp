// Temporary-and-rename writes, shared by images and text outputs.

#include "core/atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <fstream>
#include <system_error>

#include <fmt/format.h>

#include "core/error.h"

namespace stencilref {
namespace {

/// ".name.tmp-<pid>-<n>.ext" beside `path`: hidden, unique within and across processes.
std::filesystem::path temporaryPathFor(const std::filesystem::path& path) {
    // The one piece of process-wide state: a counter, so two threads writing the same name
    // never share a temporary file.
    static std::atomic<unsigned long> counter{0};
    const unsigned long n = counter.fetch_add(1, std::memory_order_relaxed);
    const std::string name =
        fmt::format(".{}.tmp-{}-{}{}", path.stem().string(), static_cast<long>(::getpid()), n,
                    path.extension().string());
    return path.parent_path() / name;
}

/// Removes the temporary file unless the write was committed (renamed into place).
class TemporaryFile {
public:
    explicit TemporaryFile(std::filesystem::path path) : m_path(std::move(path)) {}
    TemporaryFile(const TemporaryFile&) = delete;
    TemporaryFile& operator=(const TemporaryFile&) = delete;
    ~TemporaryFile() {
        if (!m_committed) {
            std::error_code ignored;
            std::filesystem::remove(m_path, ignored);
        }
    }
    const std::filesystem::path& path() const { return m_path; }
    void commit() { m_committed = true; }

private:
    std::filesystem::path m_path;
    bool m_committed = false;
};

}  // namespace

void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& temporary)>& write) {
    TemporaryFile temporary(temporaryPathFor(path));
    write(temporary.path());
    std::error_code ec;
    std::filesystem::rename(temporary.path(), path, ec);
    if (ec)
        throw Error(path.string(), fmt::format("cannot rename {} into place: {}",
                                               temporary.path().string(), ec.message()));
    temporary.commit();
}

void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes) {
    writeAtomically(path, [&](const std::filesystem::path& temporary) {
        std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
        if (!out) throw Error(path.string(), "cannot open the file for writing");
        out.write(bytes.data(), std::streamsize(bytes.size()));
        out.close();
        if (!out) throw Error(path.string(), "cannot write the file");
    });
}

}  // namespace stencilref
