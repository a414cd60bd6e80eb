// summary.md: a short Markdown table for a CI job's summary page, failures first, with totals.

#include <fmt/format.h>

#include "validate/report.h"
#include "validate/report_text.h"

namespace stencilref::validate {

using detail::markdownCell;

namespace {

/// Passing rows listed at most; the page (index.html) has them all.
constexpr std::size_t kMaxPassRows = 40;

std::string statusCell(RowStatus status) {
    switch (status) {
        case RowStatus::Pass:
            return "✅ pass";
        case RowStatus::Skip:
            return "⏭️ skip";
        case RowStatus::Fail:
            return "❌ fail";
        case RowStatus::Error:
            return "⚠️ error";
    }
    return "error";
}

std::string totalsLine(const Report& r) {
    std::size_t pass = 0, skip = 0, fail = 0, error = 0;
    for (const Row& row : r.rows)
        (row.status == RowStatus::Pass   ? pass
         : row.status == RowStatus::Skip ? skip
         : row.status == RowStatus::Fail ? fail
                                         : error) += 1;
    std::string out = fmt::format("{} {}: {} error, {} fail, {} pass", r.rows.size(),
                                  r.rows.size() == 1 ? "row" : "rows", error, fail, pass);
    if (skip > 0) out += fmt::format(", {} skipped", skip);
    out += fmt::format(" · {} wall, {} CPU", detail::formatSeconds(r.totalSeconds),
                       detail::formatSeconds(r.cpuSeconds));
    if (!r.slowestScene.empty())
        out += fmt::format(" · slowest {} ({})", markdownCell(r.slowestScene),
                           detail::formatSeconds(r.slowestSeconds));
    return out;
}

std::string goldensLine(const Report& r) {
    if (r.goldens.empty()) return r.goldensUpdated ? "Goldens: updated." : "";
    std::size_t exact = 0, bad = 0;
    for (const GoldenCheck& g : r.goldens) {
        exact += g.exact ? 1 : 0;
        bad += g.status == RowStatus::Pass ? 0 : 1;
    }
    return fmt::format(
        "Goldens: {} checked ({} exact, {} tolerant), {}{}.", r.goldens.size(), exact,
        r.goldens.size() - exact,
        bad == 0 ? std::string("all as stored") : fmt::format("{} not as stored", bad),
        r.goldensUpdated ? ", updated" : "");
}

/// A row of the table: the set tells apart a scene's rows of one variant (facing-mirrors has two
/// "stencil" rows); *why* is the message of a row that did not pass (what was not caught, the
/// error, the missing image), empty for a pass.
std::string tableRow(const Row& row) {
    return fmt::format("| {} | {} | {} | {} | {} | {} | {} |\n", statusCell(row.status),
                       markdownCell(row.scene), row.set, markdownCell(row.variant),
                       markdownCell(row.expected), markdownCell(detail::foundClasses(row)),
                       row.status == RowStatus::Pass ? std::string() : markdownCell(row.message));
}

}  // namespace

std::string reportSummary(const Report& report) {
    std::string out = fmt::format("## stencilref validate: {}\n\n{}\n",
                                  rowStatusName(report.status()), totalsLine(report));
    const std::string goldens = goldensLine(report);
    if (!goldens.empty()) out += "\n" + goldens + "\n";
    if (report.rows.empty()) return out;
    out +=
        "\n| status | scene | set | variant | expected | found | why |\n"
        "|---|---|---|---|---|---|---|\n";
    std::size_t passes = 0, hidden = 0;
    for (const std::size_t i : detail::displayOrder(report.rows)) {
        const Row& row = report.rows[i];
        if (row.status == RowStatus::Pass && passes++ >= kMaxPassRows) {
            ++hidden;
            continue;
        }
        out += tableRow(row);
    }
    if (hidden > 0)
        out += fmt::format("\n{} more passing {} in index.html.\n", hidden,
                           hidden == 1 ? "row" : "rows");
    return out;
}

}  // namespace stencilref::validate
