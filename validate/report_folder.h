#pragma once
/// A report folder written all or nothing. A run builds its report in a hidden folder beside the
/// target (`.NAME.partial-PID`) and, once every file is there, puts it in the target's place in
/// one rename (an exchange when there is an old report; the old one is then removed). Readers
/// see the old report or the new one, never a mix. While the report is built, a lock beside it
/// (`.NAME.lock`, flock(2)) makes a second run into the same folder refuse at once. A run that
/// fails or is interrupted leaves the old report as it was; the next run into the folder removes
/// the partial folder an interrupted run left. Only a report is replaced: a committed report
/// carries a manifest (kReportManifest) of every entry it wrote, and a folder holding anything
/// else, a file of the user's, is refused.

#include <filesystem>
#include <vector>

#include "core/error.h"

namespace stencilref::validate {

/// The file in a report folder that lists every entry its run wrote (JSON: `entries`).
inline constexpr const char* kReportManifest = ".report-manifest.json";

class ReportFolder {
public:
    /// Takes the lock and makes the partial folder. Throws stencilref::Error when `out` is not a
    /// folder, is a folder that holds anything its report's manifest does not list (or has no
    /// manifest and is not empty), or is locked by another run.
    explicit ReportFolder(const std::filesystem::path& out);
    /// Removes the partial folder unless commit() ran; releases the lock.
    ~ReportFolder();
    ReportFolder(const ReportFolder&) = delete;
    ReportFolder& operator=(const ReportFolder&) = delete;

    /// Where the new report is built.
    const std::filesystem::path& partial() const { return m_partial; }
    /// The report folder as the user named it.
    const std::filesystem::path& out() const { return m_out; }

    /// Throws stencilref::Error when `input` (a file or folder the run reads) is the report
    /// folder or inside it: the run replaces the folder whole, and the input with it.
    void protectInput(const std::filesystem::path& input) const;

    /// `error` with the partial folder in its file name replaced by the report folder, so that
    /// a message names the user's folder, not the temporary one.
    Error located(const Error& error) const;

    /// Writes the manifest, then puts the partial folder in the report's place. Throws
    /// stencilref::Error when it cannot.
    void commit();

private:
    std::filesystem::path m_out;     ///< as given
    std::filesystem::path m_target;  ///< absolute, links resolved
    std::filesystem::path m_partial;
    int m_lock = -1;
    bool m_committed = false;
};

}  // namespace stencilref::validate
