// index.html: the report page. One file that works from file:// with no server and no network:
// the CSS and the script are inline, the images are the relative files beside it. The rows are
// HTML (every string escaped); the detail view is built by the script from the rows' JSON, set
// as text and attributes only. The same Report gives the same bytes.

#include <map>
#include <set>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "validate/report.h"
#include "validate/report_text.h"

namespace stencilref::validate {

using detail::htmlEscape;
using nlohmann::json;

namespace {

#include "validate/report_html_assets.inc"

/// Compare's colour of the class `name` as "#rrggbb"; grey for a name compare does not know.
std::string classColourHex(const std::string& name) {
    for (int i = 1; i <= compare::kClassCount; ++i) {
        const auto cls = static_cast<compare::ArtifactClass>(i);
        if (name != compare::className(cls)) continue;
        const auto c = compare::classColour(cls);
        return fmt::format("#{:02x}{:02x}{:02x}", c[0], c[1], c[2]);
    }
    return "#888888";
}

std::string badge(RowStatus status) {
    const char* name = rowStatusName(status);
    return fmt::format("<span class=\"badge s-{0}\">{0}</span>", name);
}

std::string chip(const ClassCount& cls) {
    const std::string kind =
        cls.expected ? "expected" : (cls.fails ? "unexpected fails" : "unexpected");
    const std::string title = fmt::format("{}: {} px, {}{}", cls.name, cls.pixels,
                                          cls.expected ? "expected" : "not expected",
                                          cls.fails ? ", over its budget" : "");
    return fmt::format(
        "<span class=\"chip {}\" style=\"--c:{}\" title=\"{}\"><i></i>{}{} <b>{}</b></span>", kind,
        classColourHex(cls.name), htmlEscape(title), cls.expected ? "&#10003;" : "",
        htmlEscape(cls.name), cls.pixels);
}

std::string chips(const Row& row) {
    std::string out;
    for (const ClassCount& cls : row.classes)
        if (cls.pixels > 0 || cls.expected) out += chip(cls);
    return out;
}

std::string psnrText(const RowMetrics& m) {
    return m.psnr ? fmt::format("{:.1f} dB", *m.psnr) : std::string("&infin;");
}

std::string metricsCell(const Row& row) {
    if (row.status == RowStatus::Error && row.verdict.empty()) return "";
    const RowMetrics& m = row.metrics;
    return fmt::format(
        "<div class=\"metrics mono\"><span title=\"mean error (1/255)\">mean {:.2f}</span> "
        "<span title=\"max error (1/255) at pixel {},{}\">max {:.0f}</span><br>"
        "<span title=\"PSNR\">{}</span> <span title=\"pixels over the fail threshold\">{} &gt;fail"
        "</span></div>",
        m.meanError, m.maxX, m.maxY, m.maxError, psnrText(m), m.pixelsOverFail);
}

std::string thumb(const std::string& path, const char* what) {
    if (path.empty()) return fmt::format("<span class=\"noimg\" title=\"no {0}\">{0}</span>", what);
    return fmt::format("<img src=\"{}\" alt=\"{}\" title=\"{}\" loading=\"lazy\">",
                       htmlEscape(detail::relativeUrl(path)), what, what);
}

std::string thumbs(const RowImages& images) {
    return "<div class=\"thumbs\">" + thumb(images.reference, "reference") +
           thumb(images.test, "test") + thumb(images.diff, "diff") +
           thumb(images.classes, "classes") + "</div>";
}

std::string commandsCell(const Row& row) {
    if (row.commands.empty()) return "";
    std::string text;
    for (const std::string& command : row.commands) text += command + "\n";
    return fmt::format(
        "<details class=\"cmds\"><summary>{} cmd{}</summary><pre>{}</pre>"
        "<button class=\"copy\" type=\"button\">copy</button></details>",
        row.commands.size(), row.commands.size() == 1 ? "" : "s", htmlEscape(text));
}

std::string verdictCell(const Row& row) {
    std::string out;
    if (!row.verdict.empty())
        out += fmt::format("<b class=\"v-{0}\">{0}</b> ", htmlEscape(row.verdict));
    out += "<span class=\"reason\">" + htmlEscape(row.reason) + "</span>";
    if (!row.message.empty()) out += "<div class=\"msg\">" + htmlEscape(row.message) + "</div>";
    return out;
}

std::string rowHtml(const Row& row, std::size_t index) {
    return fmt::format(
        "<tr class=\"row s-{}\" tabindex=\"0\" data-index=\"{}\" id=\"row-{}\">"
        "<td>{}</td><td class=\"scene\"><b>{}</b><div class=\"dim mono\">{}</div></td>"
        "<td><span class=\"mono\">{}</span><div class=\"dim\">{}</div></td>"
        "<td class=\"mono\">{}</td><td>{}</td><td class=\"verdict\">{}</td><td>{}</td>"
        "<td>{}</td><td>{}</td><td>{}</td><td class=\"num mono\">{:.2f}</td></tr>\n",
        rowStatusName(row.status), index, index, badge(row.status), htmlEscape(row.scene),
        htmlEscape(row.sceneFile), row.set, htmlEscape(row.reference), htmlEscape(row.variant),
        htmlEscape(row.expected), verdictCell(row), chips(row), metricsCell(row),
        thumbs(row.images), commandsCell(row), row.seconds);
}

std::string rowsTable(const Report& report, const std::vector<std::size_t>& order) {
    std::string out =
        "<table class=\"rows\" id=\"rows\"><thead><tr><th>status</th><th>scene</th>"
        "<th>set / reference</th><th>variant</th><th>expected</th><th>verdict</th>"
        "<th>classes</th><th>metrics</th><th>reference · test · diff · classes</th>"
        "<th>reproduce</th><th>s</th></tr></thead>\n<tbody>\n";
    for (std::size_t i = 0; i < order.size(); ++i) out += rowHtml(report.rows[order[i]], i);
    if (order.empty()) out += "<tr><td colspan=\"11\" class=\"dim\">no rows</td></tr>\n";
    return out + "</tbody></table>\n";
}

struct Counts {
    std::size_t pass = 0, fail = 0, error = 0, skip = 0;
};

Counts countRows(const Report& report) {
    Counts c;
    for (const Row& row : report.rows) {
        if (row.status == RowStatus::Pass)
            ++c.pass;
        else if (row.status == RowStatus::Skip)
            ++c.skip;
        else if (row.status == RowStatus::Fail)
            ++c.fail;
        else
            ++c.error;
    }
    return c;
}

std::string settingsText(const ReportSettings& s) {
    std::string out = fmt::format("stencilref {} · spp {} · {}", htmlEscape(s.toolVersion), s.spp,
                                  s.testMode ? "--test: the user's images" : "rasterizer variants");
    if (!s.shard.empty()) out += " · shard " + htmlEscape(s.shard);
    return out +
           fmt::format(" · {} scene file{}", s.scenes.size(), s.scenes.size() == 1 ? "" : "s");
}

std::string timeText(const Report& r) {
    std::string out = fmt::format("{} wall · {} CPU", detail::formatSeconds(r.totalSeconds),
                                  detail::formatSeconds(r.cpuSeconds));
    if (!r.slowestScene.empty())
        out += fmt::format(" · slowest <b>{}</b> {}", htmlEscape(r.slowestScene),
                           detail::formatSeconds(r.slowestSeconds));
    return out;
}

std::string goldensText(const Report& r) {
    if (r.goldens.empty()) return r.goldensUpdated ? "updated" : "not checked";
    std::size_t exact = 0, failing = 0;
    std::set<std::string> whys;
    for (const GoldenCheck& g : r.goldens) {
        exact += g.exact ? 1 : 0;
        failing += g.status == RowStatus::Pass ? 0 : 1;
        if (!g.exact && !g.why.empty()) whys.insert(g.why);
    }
    std::string out = fmt::format("{} checked: {} exact, {} tolerant", r.goldens.size(), exact,
                                  r.goldens.size() - exact);
    for (const std::string& why : whys)
        out += " <span class=\"dim\">(" + htmlEscape(why) + ")</span>";
    out += failing == 0 ? std::string(" · <span class=\"t-pass\">all pass</span>")
                        : fmt::format(" · <span class=\"t-fail\">{} not as stored</span>", failing);
    return out + (r.goldensUpdated ? " · <b>updated</b>" : "");
}

std::string environmentText(const Environment& e) {
    std::string out;
    const auto item = [&](const char* what, const std::string& value) {
        if (value.empty()) return;
        if (!out.empty()) out += " · ";
        out += fmt::format("<span class=\"dim\">{}</span> {}", what, htmlEscape(value));
    };
    item("CPU", e.cpu);
    item("ISA", e.isa);
    item("Embree", e.embreeVersion);
    item("Mesa", e.mesaVersion);
    item("LLVM", e.llvmVersion);
    item("GL", e.glRenderer);
    item("OpenImageIO", e.openImageIOVersion);
    return out.empty() ? std::string("<span class=\"dim\">unknown</span>") : out;
}

std::string header(const Report& report) {
    const Counts c = countRows(report);
    const char* verdict = rowStatusName(report.status());
    return fmt::format(
        "<header class=\"top\"><div class=\"overall s-{0}\">{0}</div><div class=\"head\">"
        "<h1>stencilref validate</h1><div class=\"counts\">{1} row{2}: "
        "<span class=\"t-error\">{3} error</span> · <span class=\"t-fail\">{4} fail</span> · "
        "<span class=\"t-pass\">{5} pass</span>{10}</div></div><dl class=\"facts\">"
        "<dt>settings</dt><dd>{6}</dd><dt>time</dt><dd>{7}</dd><dt>goldens</dt><dd>{8}</dd>"
        "<dt>environment</dt><dd>{9}</dd></dl></header>\n",
        verdict, report.rows.size(), report.rows.size() == 1 ? "" : "s", c.error, c.fail, c.pass,
        settingsText(report.settings), timeText(report), goldensText(report),
        environmentText(report.environment),
        c.skip == 0 ? std::string()
                    : fmt::format(" · <span class=\"dim\">{} skipped</span>", c.skip));
}

std::string goldensTable(const Report& report) {
    if (report.goldens.empty()) return "";
    std::string out =
        "<h2 class=\"section\">goldens</h2><table class=\"rows goldens\"><thead><tr><th>status"
        "</th><th>scene</th><th>set</th><th>check</th><th>message</th></tr></thead><tbody>\n";
    for (const GoldenCheck& g : report.goldens)
        out += fmt::format(
            "<tr><td>{}</td><td><b>{}</b></td><td class=\"mono\">{}</td><td>{}</td>"
            "<td class=\"msg\">{}</td></tr>\n",
            badge(g.status), htmlEscape(g.scene), g.set,
            g.exact ? std::string("exact") : "tolerant " + htmlEscape(g.why),
            htmlEscape(g.message));
    return out + "</tbody></table>\n";
}

json legendJson() {
    json legend = json::array();
    for (int i = 1; i <= compare::kClassCount; ++i) {
        const char* name = compare::className(static_cast<compare::ArtifactClass>(i));
        legend.push_back({{"name", name}, {"colour", classColourHex(name)}});
    }
    return legend;
}

std::string urlOrEmpty(const std::string& path) {
    return path.empty() ? std::string() : detail::relativeUrl(path);
}

json rowJson(const Row& row) {
    json classes = json::array();
    for (const ClassCount& c : row.classes)
        classes.push_back({{"name", c.name},
                           {"pixels", c.pixels},
                           {"fails", c.fails},
                           {"expected", c.expected},
                           {"colour", classColourHex(c.name)}});
    const RowMetrics& m = row.metrics;
    return {{"status", rowStatusName(row.status)},
            {"scene", row.scene},
            {"sceneFile", row.sceneFile},
            {"set", row.set},
            {"reference", row.reference},
            {"variant", row.variant},
            {"expected", row.expected},
            {"verdict", row.verdict},
            {"reason", row.reason},
            {"message", row.message},
            {"classes", classes},
            {"commands", row.commands},
            {"metrics",
             {{"mean", m.meanError},
              {"max", m.maxError},
              {"maxX", m.maxX},
              {"maxY", m.maxY},
              {"rmse", m.rmse},
              {"psnr", m.psnr ? json(*m.psnr) : json(nullptr)},
              {"p99", m.p99},
              {"overFail", m.pixelsOverFail},
              {"overWarn", m.pixelsOverWarn},
              {"pixels", m.pixels}}},
            {"images",
             {{"reference", urlOrEmpty(row.images.reference)},
              {"test", urlOrEmpty(row.images.test)},
              {"diff", urlOrEmpty(row.images.diff)},
              {"classes", urlOrEmpty(row.images.classes)}}}};
}

std::string pageData(const Report& report, const std::vector<std::size_t>& order) {
    json rows = json::array();
    for (const std::size_t i : order) rows.push_back(rowJson(report.rows[i]));
    const Environment& e = report.environment;
    const json data = {{"rows", rows},
                       {"legend", legendJson()},
                       {"environment",
                        {{"CPU", e.cpu},
                         {"ISA", e.isa},
                         {"Embree", e.embreeVersion},
                         {"Mesa", e.mesaVersion},
                         {"LLVM", e.llvmVersion},
                         {"GL", e.glRenderer},
                         {"OpenImageIO", e.openImageIOVersion},
                         {"stencilref", report.settings.toolVersion}}}};
    return detail::scriptSafeJson(data.dump(-1, ' ', false, json::error_handler_t::replace));
}

}  // namespace

std::string reportHtml(const Report& report) {
    const std::vector<std::size_t> order = detail::displayOrder(report.rows);
    std::string out =
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
        "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n";
    out += fmt::format("<title>stencilref validate: {} ({} rows)</title>\n",
                       rowStatusName(report.status()), report.rows.size());
    out += std::string("<style>") + kCss + "</style>\n</head>\n<body>\n";
    out += header(report);
    out += std::string("<p class=\"help\">") + kHelp + "</p>\n<main>\n";
    out += rowsTable(report, order) + goldensTable(report) + "</main>\n";
    out += kDetailHtml;
    out += "<script type=\"application/json\" id=\"report-data\">" + pageData(report, order) +
           "</script>\n";
    out += std::string("<script>") + kScript + "</script>\n</body>\n</html>\n";
    return out;
}

}  // namespace stencilref::validate
