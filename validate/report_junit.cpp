// junit.xml: a <testsuites> root holding one testsuite, a testcase per row (classname the scene,
// name set/variant) and per golden check; a row not as expected is a <failure> naming its
// classes, an error an <error>. What it may hold is what the JUnit schema of Jenkins' xUnit
// plugin (junit-10.xsd) allows, which GitHub's and GitLab's test reporters read too: no empty
// attribute is written (an unknown value is left out), times are plain decimal seconds.

#include <fmt/format.h>

#include "validate/report.h"
#include "validate/report_text.h"

namespace stencilref::validate {

using detail::xmlEscape;

namespace {

/// The name of the root and of its one testsuite.
constexpr const char* kSuiteName = "stencilref validate";

/// Attribute text.
std::string attr(std::string_view text) { return xmlEscape(text, true); }
/// ` name="value"`, or nothing when the value is empty: junit.xml has no empty attribute.
std::string optionalAttr(const char* name, std::string_view value) {
    return value.empty() ? std::string() : fmt::format(" {}=\"{}\"", name, attr(value));
}

/// What a failing row found, for the failure's message: its unexpected and failing classes with
/// their counts ("unexpected mirror_leak 1234 px; double_blend 56 px over budget").
std::string failureSummary(const Row& row) {
    std::string out;
    for (const ClassCount& c : row.classes) {
        if (c.pixels == 0 && !c.expected) continue;
        if (!out.empty()) out += "; ";
        const char* how =
            c.expected ? (c.pixels == 0 ? "expected, missing" : "expected") : "unexpected";
        out += fmt::format("{} {} px ({}{})", c.name, c.pixels, how, c.fails ? ", fails" : "");
    }
    if (out.empty()) out = row.verdict.empty() ? "no classes" : "verdict " + row.verdict;
    return row.message.empty() ? out : row.message + ": " + out;
}

/// The body of a failure or error: everything needed to see and reproduce it.
std::string rowDetails(const Row& row) {
    std::string out = fmt::format("scene file: {}\nreference: {}\nexpected: {}\n", row.sceneFile,
                                  row.reference, row.expected);
    if (!row.verdict.empty()) out += fmt::format("verdict: {}: {}\n", row.verdict, row.reason);
    if (!row.message.empty()) out += "message: " + row.message + "\n";
    out += "found: " + detail::foundClasses(row) + "\n";
    if (!row.images.diff.empty()) out += "diff map: " + row.images.diff + "\n";
    if (!row.images.classes.empty()) out += "class map: " + row.images.classes + "\n";
    for (const std::string& command : row.commands) out += "$ " + command + "\n";
    return out;
}

std::string rowCase(const Row& row) {
    std::string out = fmt::format("    <testcase{} name=\"{}\" time=\"{:.3f}\"",
                                  optionalAttr("classname", row.scene),
                                  attr(fmt::format("{}/{}", row.set, row.variant)), row.seconds);
    if (row.status == RowStatus::Pass) return out + "/>\n";
    if (row.status == RowStatus::Skip)
        return out + fmt::format(">\n      <skipped{}/>\n    </testcase>\n",
                                 optionalAttr("message", row.message));
    const char* tag = row.status == RowStatus::Error ? "error" : "failure";
    const std::string message = row.status == RowStatus::Error ? row.message : failureSummary(row);
    return out + fmt::format(">\n      <{0}{1} type=\"{2}\">{3}</{0}>\n    </testcase>\n", tag,
                             optionalAttr("message", message),
                             row.status == RowStatus::Error ? "error" : "fail",
                             xmlEscape(rowDetails(row)));
}

std::string goldenCase(const GoldenCheck& g) {
    std::string out = fmt::format("    <testcase{} name=\"{}\" time=\"{:.3f}\"",
                                  optionalAttr("classname", g.scene),
                                  attr(fmt::format("golden/{}", g.set)), g.seconds);
    const std::string check = g.exact ? "exact" : "tolerant: " + g.why;
    if (g.status == RowStatus::Pass)
        return out + fmt::format(">\n      <system-out>{}</system-out>\n    </testcase>\n",
                                 xmlEscape(check));
    const char* tag = g.status == RowStatus::Error ? "error" : "failure";
    return out + fmt::format(">\n      <{0}{1} type=\"golden\">{2}</{0}>\n    </testcase>\n", tag,
                             optionalAttr("message", g.message),
                             xmlEscape(check + "\n" + g.message));
}

}  // namespace

std::string reportJunit(const Report& report) {
    std::size_t failures = 0, errors = 0, skipped = 0;
    const auto count = [&](RowStatus s) {
        skipped += s == RowStatus::Skip ? 1 : 0;
        failures += s == RowStatus::Fail ? 1 : 0;
        errors += s == RowStatus::Error ? 1 : 0;
    };
    for (const Row& row : report.rows) count(row.status);
    for (const GoldenCheck& g : report.goldens) count(g.status);
    const std::size_t tests = report.rows.size() + report.goldens.size();
    // The root's attributes are the suite's, less `skipped`, which the schema's <testsuites>
    // does not have.
    std::string out = fmt::format(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"{0}\" tests=\"{1}\" "
        "failures=\"{2}\" errors=\"{3}\" time=\"{4:.3f}\">\n  <testsuite name=\"{0}\" "
        "tests=\"{1}\" failures=\"{2}\" errors=\"{3}\" skipped=\"{5}\" time=\"{4:.3f}\"",
        kSuiteName, tests, failures, errors, report.totalSeconds, skipped);
    if (!report.startedAt.empty()) out += fmt::format(" timestamp=\"{}\"", attr(report.startedAt));
    if (!report.environment.hostname.empty())
        out += fmt::format(" hostname=\"{}\"", attr(report.environment.hostname));
    out += ">\n    <properties>\n";
    const auto property = [&](const char* name, const std::string& value) {
        if (!value.empty())
            out += fmt::format("      <property name=\"{}\" value=\"{}\"/>\n", name, attr(value));
    };
    property("toolVersion", report.settings.toolVersion);
    property("spp", std::to_string(report.settings.spp));
    property("shard", report.settings.shard);
    out += "    </properties>\n";
    for (const std::size_t i : detail::displayOrder(report.rows)) out += rowCase(report.rows[i]);
    for (const GoldenCheck& g : report.goldens) out += goldenCase(g);
    return out + "  </testsuite>\n</testsuites>\n";
}

}  // namespace stencilref::validate
