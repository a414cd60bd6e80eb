// Merge's file handling: report.json read only when it is a bounded regular file; row files
// checked part by part with lstat(2), opened without following links and copied as bytes.

#include "validate/merge_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstring>
#include <iterator>

#include <fmt/format.h>

#include "core/atomic_file.h"
#include "core/error.h"
#include "validate/row_folders.h"

namespace stencilref::validate {
namespace fs = std::filesystem;
namespace {

std::string reportName(const fs::path& shardDir) { return (shardDir / "report.json").string(); }

/// The row file `file` of the shard: every folder on the way a real folder, the file a regular
/// file, none a link.
void checkSource(const fs::path& shardDir, const std::string& file) {
    fs::path at = shardDir;
    const fs::path relative(file);
    for (auto part = relative.begin(); part != relative.end(); ++part) {
        at /= *part;
        struct stat st {};
        if (::lstat(at.c_str(), &st) != 0)
            throw Error(reportName(shardDir), fmt::format("names {}, which is not in the shard: {}",
                                                          file, std::strerror(errno)));
        const bool last = std::next(part) == relative.end();
        if (S_ISLNK(st.st_mode))
            throw Error(reportName(shardDir),
                        fmt::format("names {}, and {} is a symbolic link: merge copies only the "
                                    "shard's own files",
                                    file, at.string()));
        if (last ? !S_ISREG(st.st_mode) : !S_ISDIR(st.st_mode))
            throw Error(reportName(shardDir),
                        fmt::format("names {}, and {} is not a {}", file, at.string(),
                                    last ? "regular file" : "folder"));
    }
}

/// Copies the regular file `from` (opened without following a link) of at most
/// kMaxShardFileBytes to the new file `to`, block by block.
void copyBytes(const fs::path& from, const fs::path& to) {
    const int in = ::open(from.c_str(), O_RDONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
    if (in < 0) throw Error(from.string(), fmt::format("cannot open: {}", std::strerror(errno)));
    const auto fail = [&](const std::string& what) {
        ::close(in);
        throw Error(from.string(), what);
    };
    struct stat st {};
    if (::fstat(in, &st) != 0 || !S_ISREG(st.st_mode)) fail("is not a regular file");
    if (std::uintmax_t(st.st_size) > kMaxShardFileBytes)
        fail(fmt::format("is {} bytes, over the limit of {} for a row file", st.st_size,
                         kMaxShardFileBytes));
    try {
        writeAtomically(to, [&](const fs::path& temporary) {
            const int out =
                ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
            if (out < 0)
                throw Error(from.string(), fmt::format("cannot copy into the merged report: {}",
                                                       std::strerror(errno)));
            const auto refuse = [&](const std::string& what) {
                ::close(out);
                throw Error(from.string(), what);
            };
            std::array<char, 1 << 16> buffer{};
            std::uintmax_t total = 0;
            for (;;) {
                const ssize_t n = ::read(in, buffer.data(), buffer.size());
                if (n < 0 && errno == EINTR) continue;
                if (n < 0) refuse(fmt::format("cannot read: {}", std::strerror(errno)));
                if (n == 0) break;
                // The file may grow while it is read: the limit holds for what is read.
                total += std::uintmax_t(n);
                if (total > kMaxShardFileBytes)
                    refuse(fmt::format("is over the limit of {} bytes for a row file",
                                       kMaxShardFileBytes));
                for (ssize_t done = 0; done < n;) {
                    const ssize_t w = ::write(out, buffer.data() + done, std::size_t(n - done));
                    if (w < 0 && errno == EINTR) continue;
                    if (w < 0)
                        refuse(fmt::format("cannot copy into the merged report: {}",
                                           std::strerror(errno)));
                    done += w;
                }
            }
            if (::close(out) != 0)
                throw Error(from.string(), fmt::format("cannot copy into the merged report: {}",
                                                       std::strerror(errno)));
        });
    } catch (...) {
        ::close(in);
        throw;
    }
    ::close(in);
}

}  // namespace

Report readShardReport(const fs::path& shardDir) {
    const fs::path path = shardDir / "report.json";
    struct stat st {};
    if (::lstat(path.c_str(), &st) != 0)
        throw Error(path.string(),
                    fmt::format("cannot read the shard's report: {}", std::strerror(errno)));
    if (S_ISDIR(st.st_mode)) throw Error(path.string(), "is a folder, not the shard's report");
    if (!S_ISREG(st.st_mode))
        throw Error(path.string(), "is not a regular file (a link, FIFO or device is refused)");
    if (std::uintmax_t(st.st_size) > kMaxReportJsonBytes)
        throw Error(path.string(), fmt::format("is {} bytes, over the limit of {}", st.st_size,
                                               kMaxReportJsonBytes));
    return readReportJson(path);
}

void checkReportPath(const fs::path& shardDir, const std::string& file) {
    const auto refuse = [&](const char* what) {
        throw Error(reportName(shardDir), fmt::format("names the file '{}', {}", file, what));
    };
    if (file.empty()) refuse("which is empty");
    if (file.front() == '/') refuse("an absolute path: a shard's files are inside the shard");
    if (file.find('\0') != std::string::npos) refuse("which holds a NUL byte");
    std::size_t start = 0;
    for (;;) {
        const std::size_t slash = file.find('/', start);
        const std::string part = file.substr(start, slash - start);
        if (part.empty() || part == "." || part == "..")
            refuse("which has an empty, '.' or '..' part: a shard's files are inside the shard");
        if (slash == std::string::npos) break;
        start = slash + 1;
    }
    const std::string first = file.substr(0, file.find('/'));
    for (const char* reserved : kReportFiles)
        if (first == reserved) refuse("which is one of the report's own files");
}

void copyShardFiles(const std::vector<Report>& shards, const std::vector<fs::path>& shardDirs,
                    const fs::path& outDir) {
    std::map<std::string, std::size_t> owner;
    for (std::size_t k = 0; k < shards.size(); ++k)
        for (const Row& row : shards[k].rows)
            for (const std::string* file :
                 {&row.images.reference, &row.images.test, &row.images.diff, &row.images.classes,
                  &row.images.referenceExr, &row.images.testExr}) {
                if (file->empty()) continue;
                checkReportPath(shardDirs[k], *file);
                const auto [it, fresh] = owner.emplace(*file, k);
                if (!fresh) {
                    if (it->second == k) continue;  // a shard's rows share their reference
                    throw Error(reportName(shardDirs[k]),
                                fmt::format("names {}, which {} names too", *file,
                                            reportName(shardDirs[it->second])));
                }
                checkSource(shardDirs[k], *file);
                const fs::path to = outDir / *file;
                std::error_code ec;
                fs::create_directories(to.parent_path(), ec);
                if (ec)
                    throw Error(to.parent_path().string(),
                                "cannot make the folder: " + ec.message());
                copyBytes(shardDirs[k] / *file, to);
            }
}

}  // namespace stencilref::validate
