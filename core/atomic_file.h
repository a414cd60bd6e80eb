#pragma once
/// Outputs no reader ever sees half of: content goes to a temporary file beside the target,
/// renamed into place once complete. An OutputSet replaces no target before all are written, then
/// renames them one after another (a failed rename leaves those before it replaced; a folder that
/// changes in one step: validate/report_folder.h). Devices, FIFOs and links are not renamed over.

#include <filesystem>
#include <functional>
#include <memory>
#include <string_view>
#include <vector>

namespace stencilref {

/// How an output path is written.
enum class OutputKind {
    NewFile,       ///< nothing there yet: a temporary file renamed into place
    ReplaceFile,   ///< a regular file (or a link to one: the file it points to is replaced)
    WriteThrough,  ///< a character device, a FIFO or /dev/stdout: opened and written, last
};

/// Where and how an output path is written: `target` is the path that is renamed over or
/// opened (a symbolic link resolved, so that the link itself is kept).
struct OutputTarget {
    std::filesystem::path requested;  ///< the path as given
    std::filesystem::path target;     ///< the path written
    OutputKind kind = OutputKind::NewFile;
};

/// Checks `path` as an output before any work starts: its folder exists and is writable, and
/// it is nothing that cannot be written (a folder, a socket, a block device). Throws
/// stencilref::Error naming the path.
OutputTarget resolveOutput(const std::filesystem::path& path);

/// True when `a` and `b` are the same file (device and inode), whatever their spelling.
/// False when either does not exist.
bool sameFile(const std::filesystem::path& a, const std::filesystem::path& b);

/// The outputs of one run. Add every output first (each is checked then), then stage each one's
/// content, then commit: the temporary files are renamed into place one after another, and only
/// then are write-through targets (devices, FIFOs) written. An OutputSet
/// destroyed without commit() removes its temporary files and leaves every target as it was.
/// Temporary files are also removed when the process gets SIGINT or SIGTERM.
class OutputSet {
public:
    OutputSet();
    ~OutputSet();
    OutputSet(const OutputSet&) = delete;
    OutputSet& operator=(const OutputSet&) = delete;

    /// Registers an input the outputs must not overwrite (compared by device and inode); throws
    /// stencilref::Error when an output added already is that file.
    void protectInput(const std::filesystem::path& input);
    /// Checks and registers an output (resolveOutput); throws stencilref::Error when it cannot
    /// be written, is an input, or was added already.
    void add(const std::filesystem::path& output);
    /// Calls `write(temporary)` to fill the temporary file of an added output (the temporary
    /// name ends in the output's extension, so format-by-extension writers work). Different
    /// outputs may be staged on different threads at once (not while outputs are added).
    void stage(const std::filesystem::path& output,
               const std::function<void(const std::filesystem::path& temporary)>& write);
    /// Stages `bytes` as the content of an added output: the one way our outputs write bytes.
    /// Throws stencilref::Error naming the output when its temporary file cannot be written.
    void stageBytes(const std::filesystem::path& output, std::string_view bytes);
    /// Renames every staged file into place, then writes the write-through targets. Throws
    /// stencilref::Error when a rename or a write fails.
    void commit();

private:
    struct Impl;
    std::unique_ptr<Impl> m_impl;
};

/// One output written atomically: an OutputSet of one. `path` is left as it was when `write`
/// throws or the rename fails.
void writeAtomically(const std::filesystem::path& path,
                     const std::function<void(const std::filesystem::path& temporary)>& write);

/// Writes `bytes` to `path` atomically (see writeAtomically). Throws stencilref::Error.
void writeFileAtomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace stencilref
