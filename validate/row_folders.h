#pragma once
/// The folder of each scene's files inside a report: a name made from the scene file's stem that
/// is safe and unique for any set of scene files. Two `scene.json` in different folders, a stem
/// `..`, `index.html` or `x;rm -rf ~` all get folders of their own, inside the report, that no
/// report file and no other scene uses.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace stencilref::validate {

/// The longest row folder name, in bytes (a file name is at most 255; room for a suffix).
inline constexpr std::size_t kMaxRowFolderLength = 96;

/// The files at the top of a report folder, which no row folder may be called.
inline constexpr const char* kReportFiles[] = {"index.html", "report.json", "junit.xml",
                                               "summary.md"};

/// The row folder of every scene in `scenes` (the whole suite, sorted: every shard gets the same
/// answer). A folder is the stem with every byte outside [A-Za-z0-9._-] made '_' and '_' put before
/// a leading '.' or '-', cut to kMaxRowFolderLength bytes; a name taken already (compared without
/// case, for file systems that ignore it) or a report file's name gets the first free suffix `-2`,
/// `-3`...
std::map<std::filesystem::path, std::string> rowFolders(
    const std::vector<std::filesystem::path>& scenes);

}  // namespace stencilref::validate
