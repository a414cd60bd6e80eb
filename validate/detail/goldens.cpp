// Golden checks: exact where the machine matches the golden's, tolerant elsewhere.

#include "validate/detail/goldens.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "core/aov.h"
#include "core/error.h"

namespace stencilref::validate::detail {
namespace fs = std::filesystem;
namespace {

std::string metaOf(const Image& image, const char* key) {
    const auto it = image.metadata().find(key);
    return it == image.metadata().end() ? std::string() : it->second;
}

}  // namespace

std::string firstDifference(const Image& golden, const Image& fresh) {
    if (golden.width() != fresh.width() || golden.height() != fresh.height())
        return fmt::format("the size ({}x{} against {}x{})", fresh.width(), fresh.height(),
                           golden.width(), golden.height());
    std::vector<std::string> a = golden.channelNames(), b = fresh.channelNames();
    std::sort(a.begin(), a.end());
    std::sort(b.begin(), b.end());
    if (a != b)
        return fmt::format("the channels ({} against the golden's {})", fmt::join(b, ","),
                           fmt::join(a, ","));
    for (const std::string& name : a) {
        const auto x = golden.channel(name), y = fresh.channel(name);
        for (std::size_t k = 0; k < x.size(); ++k)
            if (!(x[k] == y[k] || (std::isnan(x[k]) && std::isnan(y[k]))))
                return fmt::format("channel {} at pixel ({}, {})", name,
                                   k % std::size_t(golden.width()),
                                   k / std::size_t(golden.width()));
    }
    return {};
}

GoldenCheck checkGolden(const fs::path& path, const Image& fresh, const std::string& freshName,
                        compare::CompareConfig config) {
    GoldenCheck check;
    try {
        // A FIFO or device would block or never end: only a file is read as a golden.
        std::error_code ec;
        const fs::file_status status = fs::status(path, ec);
        if (fs::exists(status) && !fs::is_regular_file(status))
            throw Error(path.string(),
                        "is not a regular file (a folder, FIFO or device is not read as a golden)");
        const Image golden = readImage(path);
        const std::string isa = metaOf(golden, aov::kMetaCpuIsa);
        const std::string embree = metaOf(golden, aov::kMetaEmbreeVersion);
        check.exact = isa == metaOf(fresh, aov::kMetaCpuIsa) &&
                      embree == metaOf(fresh, aov::kMetaEmbreeVersion);
        if (check.exact) {
            const std::string differs = firstDifference(golden, fresh);
            if (!differs.empty()) {
                check.status = RowStatus::Fail;
                check.message =
                    fmt::format("{} differs from the golden {}", differs, path.string());
            }
        } else {
            check.why = fmt::format(
                "the golden was made with {} and Embree {}, this run uses {} and Embree {}", isa,
                embree, metaOf(fresh, aov::kMetaCpuIsa), metaOf(fresh, aov::kMetaEmbreeVersion));
            config.keepClassMap = false;
            config.referenceName = path.string();
            config.testName = freshName;
            const compare::CompareResult result = compare::compare(golden, fresh, config);
            if (result.status == compare::Status::Fail) {
                check.status = RowStatus::Fail;
                check.message = result.reason;
            }
        }
    } catch (const std::exception& e) {
        // Neither exact nor tolerant: the check did not happen.
        check.exact = false;
        check.why.clear();
        check.status = RowStatus::Error;
        check.message = e.what();
    }
    return check;
}

}  // namespace stencilref::validate::detail
