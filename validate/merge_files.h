#pragma once
/// The files of a merge: reading each shard's report.json and copying the row files it names
/// into the merged report, without ever leaving the shard or the merged report. A shard is
/// untrusted input: its report.json may name any path and its folder may hold links, FIFOs or
/// devices.

#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "validate/report.h"

namespace stencilref::validate {

/// The largest report.json `merge` reads, in bytes.
inline constexpr std::uintmax_t kMaxReportJsonBytes = std::uintmax_t(256) << 20;

/// The largest row file (an image the report shows) `merge` copies, in bytes: a shard's files
/// are copied in blocks, never held whole, and a file over this (a sparse one, say) is refused.
inline constexpr std::uintmax_t kMaxShardFileBytes = std::uintmax_t(4) << 30;

/// Reads `shardDir`/report.json: a regular file (not a link, FIFO or device) of at most
/// kMaxReportJsonBytes. Throws stencilref::Error naming the file otherwise, and for what
/// readReportJson refuses.
Report readShardReport(const std::filesystem::path& shardDir);

/// Checks a path a shard's report names: relative, in '/'-separated parts none of which is
/// empty, "." or "..". Throws stencilref::Error naming `shardDir`'s report.json otherwise.
void checkReportPath(const std::filesystem::path& shardDir, const std::string& file);

/// Copies into `outDir` every row file (RowImages) of each of `shards`, read from the folder
/// `shardDirs[k]` under the same relative name. Each source must be a regular file reached
/// through real folders of its shard (no link on the way), and two shards may not name the same
/// file. Copies are regular files of at most kMaxShardFileBytes. Throws stencilref::Error naming
/// the shard and the file.
void copyShardFiles(const std::vector<Report>& shards,
                    const std::vector<std::filesystem::path>& shardDirs,
                    const std::filesystem::path& outDir);

}  // namespace stencilref::validate
