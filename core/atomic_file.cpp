// Outputs written all or nothing: temporary files renamed into place, write-through targets
// last, temporary files removed on failure and on SIGINT / SIGTERM.

#include "core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <csignal>
#include <cstring>
#include <fstream>
#include <mutex>
#include <system_error>

#include <fmt/format.h>

#include "core/error.h"

namespace stencilref {
namespace {

namespace fs = std::filesystem;

// --- Removing temporary files when the process is interrupted --------------------------------
//
// A signal handler may only call async-signal-safe functions, so the live temporary files are
// kept in a fixed table of C strings that the handler walks with unlink(). This table is the
// one piece of process-wide state here: signals are process-wide too.

constexpr std::size_t kSlots = 256;
constexpr std::size_t kSlotPath = 4096;
enum SlotState : int { kFree, kClaimed, kLive };
struct Slot {
    std::atomic<int> state{kFree};
    char path[kSlotPath] = {};
};
std::array<Slot, kSlots> g_slots;
std::once_flag g_handlersInstalled;

extern "C" void removeTemporariesAndReraise(int signal) {
    for (Slot& slot : g_slots)
        if (slot.state.load(std::memory_order_acquire) == kLive) ::unlink(slot.path);
    std::signal(signal, SIG_DFL);
    std::raise(signal);
}

void installHandlers() {
    for (const int signal : {SIGINT, SIGTERM}) {
        struct sigaction current {};
        // Leave a handler someone else installed (or an ignored signal) alone.
        if (::sigaction(signal, nullptr, &current) == 0 && current.sa_handler != SIG_DFL) continue;
        struct sigaction action {};
        action.sa_handler = removeTemporariesAndReraise;
        sigemptyset(&action.sa_mask);
        ::sigaction(signal, &action, nullptr);
    }
}

/// Registers `path` for removal on SIGINT / SIGTERM; returns its slot, or -1 when the table is
/// full or the path too long (the file is then still removed on every normal path).
int registerTemporary(const fs::path& path) {
    std::call_once(g_handlersInstalled, installHandlers);
    const std::string& text = path.native();
    if (text.size() >= kSlotPath) return -1;
    for (std::size_t i = 0; i < kSlots; ++i) {
        int expected = kFree;
        if (!g_slots[i].state.compare_exchange_strong(expected, kClaimed)) continue;
        std::memcpy(g_slots[i].path, text.c_str(), text.size() + 1);
        g_slots[i].state.store(kLive, std::memory_order_release);
        return int(i);
    }
    return -1;
}

void unregisterTemporary(int slot) {
    if (slot >= 0) g_slots[std::size_t(slot)].state.store(kFree, std::memory_order_release);
}

/// A temporary file that is removed unless committed.
class TemporaryFile {
public:
    explicit TemporaryFile(fs::path path)
        : m_path(std::move(path)), m_slot(registerTemporary(m_path)) {}
    TemporaryFile(const TemporaryFile&) = delete;
    TemporaryFile& operator=(const TemporaryFile&) = delete;
    ~TemporaryFile() {
        if (!m_committed) {
            std::error_code ignored;
            fs::remove(m_path, ignored);
        }
        unregisterTemporary(m_slot);
    }
    const fs::path& path() const { return m_path; }
    void commit() { m_committed = true; }

private:
    fs::path m_path;
    int m_slot;
    bool m_committed = false;
};

/// ".stencilref-<pid>-<n><ext>" in `folder`: hidden, unique within and across processes, and
/// short, so that a valid output name of 249 characters still has a valid temporary name.
fs::path temporaryPathIn(const fs::path& folder, const fs::path& extension) {
    static std::atomic<unsigned long> counter{0};
    const unsigned long n = counter.fetch_add(1, std::memory_order_relaxed);
    return folder /
           fmt::format(".stencilref-{}-{}{}", static_cast<long>(::getpid()), n, extension.string());
}

/// /dev/stdout, /dev/stderr, /dev/fd/N and /proc/self/fd/N name an open descriptor of this
/// process, whatever it is (a pipe, a terminal, a file the shell opened): always written through.
bool namesADescriptor(const fs::path& path) {
    const std::string& p = path.native();
    return p == "/dev/stdout" || p == "/dev/stderr" || p.starts_with("/dev/fd/") ||
           p.starts_with("/proc/self/fd/");
}

/// Follows a chain of symbolic links to the path it ends at (which may not exist yet).
fs::path followLinks(const fs::path& path) {
    fs::path p = path;
    for (int hops = 0; hops < 40; ++hops) {
        std::error_code ec;
        if (!fs::is_symlink(fs::symlink_status(p, ec))) return p;
        const fs::path link = fs::read_symlink(p, ec);
        if (ec) throw Error(path.string(), "cannot read the symbolic link: " + ec.message());
        p = link.is_absolute() ? link : p.parent_path() / link;
    }
    throw Error(path.string(), "too many levels of symbolic links");
}

fs::path folderOf(const fs::path& path) {
    return path.has_parent_path() ? path.parent_path() : fs::path(".");
}

/// Writes `size` bytes at `data` to `fd`, retrying short writes and EINTR. Returns 0, or the
/// errno of the write that failed (ENOSPC on a full disk).
int writeAll(int fd, const char* data, std::size_t size) {
    while (size > 0) {
        const ssize_t written = ::write(fd, data, size);
        if (written < 0 && errno == EINTR) continue;
        if (written <= 0) return written < 0 ? errno : EIO;
        data += written;
        size -= std::size_t(written);
    }
    return 0;
}

void writeThrough(const OutputTarget& out, const fs::path& content) {
    const std::string name = out.requested.string();
    std::ifstream in(content, std::ios::binary);
    if (!in) throw Error(name, "cannot read back the staged output");
    // O_APPEND: a descriptor the shell opened for `>>` must not be truncated; for devices and
    // FIFOs it changes nothing.
    const int fd = ::open(out.target.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
    if (fd < 0) throw Error(name, fmt::format("cannot open for writing: {}", std::strerror(errno)));
    std::array<char, 1 << 16> buffer;
    int failure = 0;
    while (failure == 0 && in) {
        in.read(buffer.data(), std::streamsize(buffer.size()));
        failure = writeAll(fd, buffer.data(), std::size_t(in.gcount()));
    }
    ::close(fd);
    if (failure != 0) throw Error(name, fmt::format("cannot write: {}", std::strerror(failure)));
}

}  // namespace

OutputTarget resolveOutput(const fs::path& path) {
    const std::string name = path.string();
    if (path.empty()) throw Error("", "an output path is empty");
    OutputTarget out{path, path, OutputKind::NewFile};
    if (namesADescriptor(path)) {
        out.kind = OutputKind::WriteThrough;
        return out;
    }
    out.target = followLinks(path);
    std::error_code ec;
    const fs::file_status status = fs::status(out.target, ec);
    switch (status.type()) {
        case fs::file_type::not_found:
            out.kind = OutputKind::NewFile;
            break;
        case fs::file_type::regular:
            out.kind = OutputKind::ReplaceFile;
            break;
        case fs::file_type::character:
        case fs::file_type::fifo:
            out.kind = OutputKind::WriteThrough;
            return out;
        case fs::file_type::directory:
            throw Error(name, "is a folder, not a file");
        default:
            throw Error(name, "is not a regular file, a character device or a FIFO");
    }
    const fs::path folder = folderOf(out.target);
    if (!fs::is_directory(folder, ec))
        throw Error(name, fmt::format("the folder {} does not exist", folder.string()));
    if (::access(folder.c_str(), W_OK | X_OK) != 0)
        throw Error(name, fmt::format("the folder {} is not writable", folder.string()));
    return out;
}

bool sameFile(const fs::path& a, const fs::path& b) {
    struct stat sa {
    }, sb{};
    if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
    return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

struct OutputSet::Impl {
    struct Entry {
        OutputTarget out;
        std::unique_ptr<TemporaryFile> temporary;
    };
    std::vector<fs::path> inputs;
    std::vector<Entry> entries;

    Entry& find(const fs::path& output) {
        for (Entry& e : entries)
            if (e.out.requested == output) return e;
        throw Error(output.string(), "internal: an output was staged without being added");
    }
};

OutputSet::OutputSet() : m_impl(std::make_unique<Impl>()) {}
OutputSet::~OutputSet() = default;

void OutputSet::protectInput(const fs::path& input) {
    for (const Impl::Entry& e : m_impl->entries)
        if (sameFile(e.out.target, input))
            throw Error(
                e.out.requested.string(),
                fmt::format("is also an input ({}): it would be overwritten", input.string()));
    m_impl->inputs.push_back(input);
}

void OutputSet::add(const fs::path& output) {
    OutputTarget out = resolveOutput(output);
    for (const fs::path& input : m_impl->inputs)
        if (sameFile(out.target, input))
            throw Error(
                output.string(),
                fmt::format("is also an input ({}): it would be overwritten", input.string()));
    for (const Impl::Entry& e : m_impl->entries)
        if (e.out.target.lexically_normal() == out.target.lexically_normal() ||
            sameFile(e.out.target, out.target))
            throw Error(output.string(),
                        fmt::format("is the same file as the output {}", e.out.requested.string()));
    m_impl->entries.push_back({std::move(out), nullptr});
}

void OutputSet::stage(const fs::path& output,
                      const std::function<void(const fs::path& temporary)>& write) {
    Impl::Entry& e = m_impl->find(output);
    // Write-through content waits in the system's temporary folder: a device has no folder.
    const fs::path folder =
        e.out.kind == OutputKind::WriteThrough ? fs::temp_directory_path() : folderOf(e.out.target);
    e.temporary.reset();
    e.temporary =
        std::make_unique<TemporaryFile>(temporaryPathIn(folder, e.out.requested.extension()));
    try {
        write(e.temporary->path());
    } catch (...) {
        e.temporary.reset();
        throw;
    }
}

void OutputSet::commit() {
    for (const Impl::Entry& e : m_impl->entries)
        if (!e.temporary)
            throw Error(e.out.requested.string(), "internal: an output was never written");
    for (Impl::Entry& e : m_impl->entries) {
        if (e.out.kind == OutputKind::WriteThrough) continue;
        std::error_code ec;
        fs::rename(e.temporary->path(), e.out.target, ec);
        if (ec)
            throw Error(e.out.requested.string(),
                        fmt::format("cannot rename {} into place: {}", e.temporary->path().string(),
                                    ec.message()));
        e.temporary->commit();
    }
    for (Impl::Entry& e : m_impl->entries)
        if (e.out.kind == OutputKind::WriteThrough) writeThrough(e.out, e.temporary->path());
    m_impl->entries.clear();  // removes the write-through contents
}

void OutputSet::stageBytes(const fs::path& output, std::string_view bytes) {
    stage(output, [&](const fs::path& temporary) {
        const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
        if (fd < 0)
            throw Error(output.string(),
                        fmt::format("cannot open the file for writing: {}", std::strerror(errno)));
        int failure = writeAll(fd, bytes.data(), bytes.size());
        if (::close(fd) != 0 && failure == 0) failure = errno;
        if (failure != 0)
            throw Error(output.string(),
                        fmt::format("cannot write the file: {}", std::strerror(failure)));
    });
}

void writeAtomically(const fs::path& path,
                     const std::function<void(const fs::path& temporary)>& write) {
    OutputSet outputs;
    outputs.add(path);
    outputs.stage(path, write);
    outputs.commit();
}

void writeFileAtomically(const fs::path& path, std::string_view bytes) {
    OutputSet outputs;
    outputs.add(path);
    outputs.stageBytes(path, bytes);
    outputs.commit();
}

}  // namespace stencilref
