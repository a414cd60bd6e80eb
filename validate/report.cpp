// The report's model: row statuses and the verdict of the whole run; writing its four files.

#include "validate/report.h"

#include <algorithm>
#include <string_view>

#include "core/atomic_file.h"
#include "core/error.h"

namespace stencilref::validate {

const char* rowStatusName(RowStatus status) {
    switch (status) {
        case RowStatus::Pass:
            return "pass";
        case RowStatus::Skip:
            return "skip";
        case RowStatus::Fail:
            return "fail";
        case RowStatus::Error:
            return "error";
    }
    return "error";
}

RowStatus Report::status() const {
    RowStatus worst = RowStatus::Pass;
    // A skipped row says nothing against the run.
    const auto take = [&](RowStatus s) {
        worst = std::max(worst, s == RowStatus::Skip ? RowStatus::Pass : s);
    };
    for (const Row& row : rows) take(row.status);
    for (const GoldenCheck& golden : goldens) take(golden.status);
    return worst;
}

int Report::exitCode() const {
    switch (status()) {
        case RowStatus::Pass:
        case RowStatus::Skip:
            return 0;
        case RowStatus::Fail:
            return 1;
        case RowStatus::Error:
            return 2;
    }
    return 2;
}

void writeReport(const Report& given, const std::filesystem::path& dir) {
    Report report = given;
    addThumbnails(report, dir);
    const std::pair<const char*, std::string> files[] = {
        {"report.json", reportJson(report)},
        {"index.html", reportHtml(report)},
        {"junit.xml", reportJunit(report)},
        {"summary.md", reportSummary(report)},
    };
    OutputSet outputs;
    for (const auto& [name, bytes] : files) outputs.add(dir / name);
    for (const auto& [name, bytes] : files) outputs.stageBytes(dir / name, bytes);
    outputs.commit();
}

}  // namespace stencilref::validate
