// The report's model: row statuses and the verdict of the whole run; writing its four files.

#include "validate/report.h"

#include <algorithm>
#include <fstream>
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

namespace {

void writeBytes(const std::filesystem::path& path, std::string_view bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw Error(path.string(), "cannot write");
}

}  // namespace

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
    // Not a structured binding: clang before 16 cannot capture one in a lambda (the fuzz preset).
    for (const auto& file : files)
        outputs.stage(dir / file.first, [&](const std::filesystem::path& temporary) {
            writeBytes(temporary, file.second);
        });
    outputs.commit();
}

}  // namespace stencilref::validate
