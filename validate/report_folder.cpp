// The report folder's partial copy, its lock and the one-rename commit.

#include "validate/report_folder.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <fmt/format.h>

#include "core/error.h"

namespace stencilref::validate {
namespace fs = std::filesystem;
namespace {

/// `path` made absolute with its links resolved as far as it exists.
fs::path resolved(const fs::path& path) {
    std::error_code ec;
    fs::path p = fs::weakly_canonical(fs::absolute(path), ec);
    return ec ? fs::absolute(path).lexically_normal() : p;
}

/// Whether `inner` is `outer` or below it (both resolved).
bool isWithin(const fs::path& inner, const fs::path& outer) {
    auto i = inner.begin();
    for (auto o = outer.begin(); o != outer.end(); ++o, ++i) {
        if (o->empty()) continue;  // a trailing separator
        if (i == inner.end() || *i != *o) return false;
    }
    return true;
}

}  // namespace

ReportFolder::ReportFolder(const fs::path& out) : m_out(out) {
    const std::string name = out.string();
    if (out.empty()) throw Error("--out", "the report folder is empty");
    m_target = resolved(out);
    const fs::path parent = m_target.parent_path();
    const std::string leaf = m_target.filename().string();
    if (leaf.empty() || leaf == "." || leaf == ".." || m_target == m_target.root_path())
        throw Error(name, "cannot be a report folder (it has no name of its own)");
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (ec) throw Error(parent.string(), "cannot make the folder: " + ec.message());

    const fs::path lock = parent / ("." + leaf + ".lock");
    m_lock = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (m_lock < 0)
        throw Error(lock.string(),
                    fmt::format("cannot open the report's lock: {}", std::strerror(errno)));
    if (::flock(m_lock, LOCK_EX | LOCK_NB) != 0) {
        const int why = errno;
        ::close(m_lock);
        m_lock = -1;
        throw Error(name,
                    why == EWOULDBLOCK
                        ? fmt::format("another run is writing this report now (it holds "
                                      "{}); wait for it or choose another folder",
                                      lock.string())
                        : fmt::format("cannot lock {}: {}", lock.string(), std::strerror(why)));
    }
    try {
        const fs::file_status status = fs::symlink_status(m_target, ec);
        if (fs::exists(status)) {
            if (!fs::is_directory(status)) throw Error(name, "is not a folder");
            const bool empty = fs::is_empty(m_target, ec);
            if (!empty && !fs::exists(m_target / "report.json", ec))
                throw Error(name,
                            "holds files but no report (report.json): a run replaces the folder "
                            "whole, so it must be new, empty or a report");
        }
        // Partial folders left by interrupted runs: ours to remove, since we hold the lock.
        const std::string prefix = "." + leaf + ".partial-";
        for (const fs::directory_entry& entry : fs::directory_iterator(parent, ec))
            if (entry.path().filename().string().rfind(prefix, 0) == 0)
                fs::remove_all(entry.path(), ec);
        m_partial = parent / (prefix + std::to_string(::getpid()));
        fs::create_directory(m_partial, ec);
        if (ec)
            throw Error(m_partial.string(),
                        "cannot make the report's partial folder: " + ec.message());
    } catch (...) {
        ::close(m_lock);
        m_lock = -1;
        throw;
    }
}

ReportFolder::~ReportFolder() {
    std::error_code ec;
    if (!m_committed && !m_partial.empty()) fs::remove_all(m_partial, ec);
    if (m_lock >= 0) ::close(m_lock);
}

void ReportFolder::protectInput(const fs::path& input) const {
    if (isWithin(resolved(input), m_target))
        throw Error(input.string(),
                    fmt::format("is an input inside the report folder {}, which a run replaces "
                                "whole: move it out or choose another --out",
                                m_out.string()));
}

void ReportFolder::commit() {
    std::error_code ec;
    const bool old = fs::exists(fs::symlink_status(m_target, ec));
    if (!old) {
        if (::renameat2(AT_FDCWD, m_partial.c_str(), AT_FDCWD, m_target.c_str(),
                        RENAME_NOREPLACE) != 0)
            throw Error(m_out.string(), fmt::format("cannot put the new report in place: {}",
                                                    std::strerror(errno)));
        m_committed = true;
        return;
    }
    if (::renameat2(AT_FDCWD, m_partial.c_str(), AT_FDCWD, m_target.c_str(), RENAME_EXCHANGE) !=
        0) {
        // A file system without the exchange: two renames, the old report set aside first.
        if (errno != EINVAL && errno != ENOSYS)
            throw Error(m_out.string(), fmt::format("cannot put the new report in place: {}",
                                                    std::strerror(errno)));
        const fs::path aside = m_partial.string() + ".old";
        fs::rename(m_target, aside, ec);
        if (!ec) {
            fs::rename(m_partial, m_target, ec);
            std::error_code back;
            if (ec) fs::rename(aside, m_target, back);  // the old report back in its place
        }
        if (ec) throw Error(m_out.string(), "cannot put the new report in place: " + ec.message());
        m_committed = true;
        fs::remove_all(aside, ec);
        return;
    }
    // m_partial now holds the old report.
    m_committed = true;
    fs::remove_all(m_partial, ec);
}

}  // namespace stencilref::validate
