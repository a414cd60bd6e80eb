// The report folder's partial copy, its lock and the one-rename commit.

#include "validate/report_folder.h"

#include <fcntl.h>
#include <stdio.h>  // renameat2
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <string>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/json.h"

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

/// The manifest's own limit: a report of a million files is far below it.
constexpr std::uintmax_t kMaxManifestBytes = 256u << 20;

/// Every entry below `folder` (files, folders, links, not followed), relative, generic, the
/// manifest itself left out.
std::set<std::string> entriesBelow(const fs::path& folder) {
    std::set<std::string> entries;
    std::error_code ec;
    for (fs::recursive_directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string entry = it->path().lexically_relative(folder).generic_string();
        if (entry != kReportManifest) entries.insert(entry);
    }
    if (ec) throw Error(folder.string(), "cannot list the folder: " + ec.message());
    return entries;
}

/// The entries the manifest of the report in `folder` lists; nullopt when it has none. Read as
/// every JSON file from outside is (parseJson: located errors, bounded depth).
std::optional<std::set<std::string>> manifestOf(const fs::path& folder, const std::string& name) {
    const fs::path file = folder / kReportManifest;
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(file, ec);
    if (!fs::exists(status)) return std::nullopt;
    const std::uintmax_t size = fs::is_regular_file(status) ? fs::file_size(file, ec) : 0;
    if (!fs::is_regular_file(status) || ec || size > kMaxManifestBytes)
        throw Error(file.string(),
                    fmt::format("is not a stencilref report's manifest (a regular file of at most "
                                "{} MiB): the folder {} is not replaced",
                                kMaxManifestBytes >> 20, name));
    std::ifstream in(file, std::ios::binary);
    const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    const JsonDocument manifest = parseJson(text, file.string());
    const auto list =
        manifest.value.is_object() ? manifest.value.find("entries") : manifest.value.end();
    if (list == manifest.value.end() || !list->is_array())
        throw Error(
            file.string(), "/entries",
            "expected the list of the report's files; the folder " + name + " is not replaced");
    std::set<std::string> entries;
    for (const Json& entry : *list)
        if (entry.is_string()) entries.insert(entry.get<std::string>());
    return entries;
}

/// Throws unless `target` may be replaced whole: missing, an empty folder, or a folder whose
/// every entry a stencilref report wrote (its manifest lists them). Anything else in it, a file
/// of the user's, would be lost with the old report. Without `walk`, only whether it has a
/// manifest.
void checkReplaceable(const fs::path& target, const std::string& name, bool walk = true) {
    std::error_code ec;
    const fs::file_status status = fs::symlink_status(target, ec);
    if (!fs::exists(status)) return;
    if (!fs::is_directory(status)) throw Error(name, "is not a folder");
    if (fs::is_empty(target, ec)) return;
    const std::optional<std::set<std::string>> written = manifestOf(target, name);
    if (!written)
        throw Error(name, fmt::format("holds files but is not a report stencilref wrote (it has no "
                                      "{}, which older versions did not write either): a run "
                                      "replaces the folder whole, so remove it or choose a new "
                                      "or empty --out",
                                      kReportManifest));
    if (!walk) return;
    for (const std::string& entry : entriesBelow(target))
        if (!written->contains(entry))
            throw Error(name, fmt::format("holds {}, which its report did not write: a run "
                                          "replaces the folder whole, so move it out or choose "
                                          "another --out",
                                          entry));
}

/// Whether `file` is `prefix` then a process id, with ".old" after it or not: the names of the
/// partial folders of runs into the same report.
bool isPartialName(const std::string& file, const std::string& prefix) {
    if (file.rfind(prefix, 0) != 0) return false;
    std::string_view rest = std::string_view(file).substr(prefix.size());
    if (rest.ends_with(".old")) rest.remove_suffix(4);
    return !rest.empty() && rest.find_first_not_of("0123456789") == std::string_view::npos;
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
    // Before the lock, what no report could be (a file, a folder without a manifest), so that
    // such an --out leaves no lock file beside it; the walk over the old report once, after.
    checkReplaceable(m_target, name, false);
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
        checkReplaceable(m_target, name);  // again, now that no other run can change it
        // Partial folders left by interrupted runs: ours to remove, since we hold the lock.
        const std::string prefix = "." + leaf + ".partial-";
        for (const fs::directory_entry& entry : fs::directory_iterator(parent, ec))
            if (isPartialName(entry.path().filename().string(), prefix))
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

Error ReportFolder::located(const Error& error) const {
    const std::string& file = error.file();
    const std::string partial = m_partial.string();
    if (partial.empty() || file.rfind(partial, 0) != 0) return error;
    return Error((m_out / fs::path(file.substr(partial.size())).relative_path()).string(),
                 error.location(), error.message());
}

void ReportFolder::commit() {
    // The manifest lets the next run tell this report from a folder of the user's.
    nlohmann::json manifest = {{"stencilrefReport", 1}, {"entries", nlohmann::json::array()}};
    for (const std::string& entry : entriesBelow(m_partial)) manifest["entries"].push_back(entry);
    writeFileAtomically(
        m_partial / kReportManifest,
        manifest.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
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
