// The page, junit.xml and summary.md: hostile strings come out escaped, the structure counts
// what the report holds, the same report gives the same bytes, and writeReport writes all four.

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/image.h"

#include "tests/validate/sample_report.h"
#include "validate/report.h"

namespace stencilref::validate {
namespace {

namespace fs = std::filesystem;
using testing::hostileReport;
using testing::sampleReport;

std::size_t occurrences(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
        ++n;
    return n;
}

/// The text of the page's <script type="application/json"> element.
std::string pageData(const std::string& html) {
    const std::string open = "<script type=\"application/json\" id=\"report-data\">";
    const std::size_t begin = html.find(open) + open.size();
    return html.substr(begin, html.find("</script>", begin) - begin);
}

TEST(ReportHtml, EscapesHostileStrings) {
    const std::string html = reportHtml(hostileReport());
    EXPECT_EQ(occurrences(html, "</script>"), 2u);  // the data's and the script's own
    EXPECT_EQ(occurrences(html, "<script"), 2u);
    EXPECT_EQ(occurrences(html, "<img src=x"), 0u);
    EXPECT_EQ(occurrences(html, "onerror=alert(1)>"), 0u);
    EXPECT_EQ(occurrences(html, "\"><script>alert(1)"), 0u);  // the image path
    // In the data, the markup characters are \u escapes (the page sets them as text).
    EXPECT_NE(html.find("\\u003c/script\\u003e\\u003cimg src=x onerror=alert(1)\\u003e"),
              std::string::npos);
}

TEST(ReportHtml, ScriptDataIsReportJsonWithoutMarkup) {
    const Report report = hostileReport();
    const std::string data = pageData(reportHtml(report));
    EXPECT_EQ(data.find_first_of("<>&"), std::string::npos);
    // One schema: the page's data is report.json's own document.
    EXPECT_EQ(nlohmann::json::parse(data), nlohmann::json::parse(reportJson(report)));
    const nlohmann::json j = nlohmann::json::parse(data);
    ASSERT_EQ(j["rows"].size(), 3u);
    EXPECT_EQ(j["rows"][0]["scene"], "broken" + testing::kHostile);  // report order
    EXPECT_EQ(j["rows"][0]["status"], "error");
    EXPECT_EQ(j["rows"][2]["status"], "fail");
}

TEST(ReportHtml, EscapesLineSeparatorsInScriptData) {
    Report report = sampleReport();
    report.rows[0].message =
        "a\xE2\x80\xA8"
        "b\xE2\x80\xA9"
        "c";
    const std::string data = pageData(reportHtml(report));
    EXPECT_EQ(data.find("\xE2\x80\xA8"), std::string::npos);
    EXPECT_NE(data.find("a\\u2028b\\u2029c"), std::string::npos);
}

TEST(ReportHtml, SameReportSameBytes) {
    EXPECT_EQ(reportHtml(sampleReport()), reportHtml(sampleReport()));
    EXPECT_EQ(reportJunit(sampleReport()), reportJunit(sampleReport()));
    EXPECT_EQ(reportSummary(sampleReport()), reportSummary(sampleReport()));
}

TEST(ReportHtml, LegendHasCompareColoursAndNothingFromTheNetwork) {
    const std::string html = reportHtml(sampleReport());
    const nlohmann::json legend = nlohmann::json::parse(pageData(html))["legend"];
    // The class map's colours (docs/compare.md): mirror_leak cyan, edge yellow.
    const auto colour = [&](const std::string& name) {
        for (const auto& c : legend)
            if (c["name"] == name) return c["colour"].get<std::string>();
        return std::string();
    };
    EXPECT_EQ(colour("mirror_leak"), "#00ffff");
    EXPECT_EQ(colour("edge"), "#ffff00");
    EXPECT_EQ(html.find("http"), std::string::npos);       // nothing from the network
    EXPECT_EQ(html.find("@@REPORT_"), std::string::npos);  // every marker of the page filled
}

TEST(ReportJunit, OneTestcasePerRowAndGolden) {
    const std::string xml = reportJunit(sampleReport());
    EXPECT_EQ(occurrences(xml, "<testsuite "), 1u);
    EXPECT_EQ(occurrences(xml, "<testcase "), 5u);
    EXPECT_EQ(occurrences(xml, "<failure "), 1u);
    EXPECT_EQ(occurrences(xml, "<error "), 1u);
    EXPECT_NE(xml.find("tests=\"5\" failures=\"1\" errors=\"1\""), std::string::npos);
    EXPECT_NE(xml.find("<testcase classname=\"teapot\" name=\"0/naive\""), std::string::npos);
    EXPECT_NE(xml.find("<testcase classname=\"demo\" name=\"golden/0\""), std::string::npos);
    EXPECT_NE(xml.find("mirror_leak 9120 px (unexpected, fails); double_blend 3814 px"),
              std::string::npos);
}

TEST(ReportJunit, EscapesHostileStrings) {
    Report report = hostileReport();
    report.rows[0].message += std::string("\x01\x1b", 2);
    const std::string xml = reportJunit(report);
    EXPECT_EQ(occurrences(xml, "<img"), 0u);
    EXPECT_EQ(occurrences(xml, "]]>"), 0u);
    EXPECT_EQ(occurrences(xml, "<script"), 0u);
    EXPECT_EQ(xml.find_first_of(std::string("\x01\x1b", 2)), std::string::npos);
    EXPECT_NE(xml.find("&lt;/script&gt;&lt;img src=x onerror=alert(1)&gt; &quot;q&quot; "
                       "&apos;a&apos; &amp; ]]&gt; | new&#10;line\""),
              std::string::npos);  // in an attribute, the newline is a reference
}

TEST(ReportSummary, TableFailuresFirstWithTotals) {
    const std::string md = reportSummary(sampleReport());
    EXPECT_NE(md.find("## stencilref validate: error"), std::string::npos);
    EXPECT_NE(md.find("3 rows: 1 error, 1 fail, 1 pass"), std::string::npos);
    EXPECT_NE(md.find("| status | scene | set | variant | expected | found | why |"),
              std::string::npos);
    // A failing row says why: its message.
    const std::size_t fail = md.find(
        "| ❌ fail | teapot | 0 | naive | pass | edge 212, mirror_leak 9120, "
        "double_blend 3814 | unexpected classes: mirror_leak, double_blend |");
    ASSERT_NE(fail, std::string::npos) << md;
    EXPECT_LT(md.find("| ⚠️ error | broken | 0 |"), fail);
    EXPECT_NE(md.find("expected 3 positive numbers |"), std::string::npos) << md;
    EXPECT_LT(fail, md.find("| ✅ pass | demo | 0 | stencil | edge | edge 61 |  |"));
}

TEST(ReportSummary, TheSetTellsApartRowsOfOneSceneAndVariant) {
    // facing-mirrors has two expectation sets, each with a "stencil" row.
    Report report = sampleReport();
    Row second = report.rows[1];
    second.set = 1;
    report.rows.insert(report.rows.begin() + 2, second);
    const std::string md = reportSummary(report);
    EXPECT_NE(md.find("| ✅ pass | demo | 0 | stencil |"), std::string::npos) << md;
    EXPECT_NE(md.find("| ✅ pass | demo | 1 | stencil |"), std::string::npos) << md;
    EXPECT_NE(md.find("4 rows:"), std::string::npos) << md;
    report.rows = {report.rows[1]};
    EXPECT_NE(reportSummary(report).find("1 row: 0 error, 0 fail, 1 pass"), std::string::npos);
}

TEST(ReportSummary, EscapesCells) {
    const std::string md = reportSummary(hostileReport());
    EXPECT_EQ(occurrences(md, "<img"), 0u);
    EXPECT_NE(md.find("&lt;/script&gt;&lt;img src=x onerror=alert(1)&gt; \"q\" 'a' &amp; ]]&gt; "
                      "\\| new<br>line"),
              std::string::npos);
    std::istringstream lines(md);
    for (std::string line; std::getline(lines, line);) {
        if (line.rfind("| ", 0) == 0) {
            EXPECT_EQ(occurrences(line, " | ") + 2, 8u) << line;
        }
    }
}

TEST(WriteReport, WritesTheFourFiles) {
    const fs::path dir =
        fs::temp_directory_path() / ("stencilref-write-report-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Report report = sampleReport();
    writeReport(report, dir);
    for (const char* name : {"index.html", "report.json", "junit.xml", "summary.md"})
        EXPECT_TRUE(fs::is_regular_file(dir / name)) << name;
    EXPECT_EQ(readReportJson(dir / "report.json"), report);
    std::size_t files = 0;
    for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++files;
    EXPECT_EQ(files, 4u);  // no temporary left
    fs::remove_all(dir);
}

TEST(ReportThumbnails, SmallCopiesKeepALoneFailingPixel) {
    const fs::path dir =
        fs::temp_directory_path() / ("stencilref-thumbnails-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "rows" / "a");
    writeImage(Image(640, 480, {0.25f, 0.25f, 0.25f}), dir / "rows/a/reference.png");
    Image diff(640, 480, {0.0f, 0.0f, 0.0f});
    for (std::size_t c = 0; c < 3; ++c) diff.at(c, 401, 233) = 1.0f;  // one failing pixel
    writeImage(diff, dir / "rows/a/diff.png");
    writeImage(Image(100, 50), dir / "rows/a/test.png");  // narrower than a thumbnail
    writeImage(Image(640, 480), dir / "outside.png");

    Report report;
    Row row;
    row.images.reference = "rows/a/reference.png";
    row.images.diff = "rows/a/diff.png";
    row.images.test = "rows/a/test.png";
    row.images.classes = "rows/a/../../outside.png";  // with .., refused wherever it leads
    report.rows = {row, row};
    report.rows[1].images.reference = "rows/a/test.png";
    writeImage(Image(1400, 70), dir / "rows/a/wide.png");  // wider than a preview
    report.rows[1].images.diff = "rows/a/wide.png";
    addThumbnails(report, dir);

    const RowImages& im = report.rows[0].images;
    EXPECT_EQ(im.thumbnails.reference, "rows/a/reference.thumb.png");
    EXPECT_EQ(im.thumbnails.diff, "rows/a/diff.thumb.png");
    EXPECT_EQ(im.thumbnails.test, "");     // 100 px wide: the list shows the image itself
    EXPECT_EQ(im.thumbnails.classes, "");  // a path with ..: refused
    EXPECT_FALSE(fs::exists(dir / "outside.thumb.png"));
    EXPECT_EQ(im.width, 640);  // the first image's size
    EXPECT_EQ(im.height, 480);
    EXPECT_EQ(report.rows[1].images.width, 100);
    EXPECT_EQ(im.previews.diff, "");  // 640 px: the image itself serves the detail view
    EXPECT_EQ(report.rows[1].images.previews.diff, "rows/a/wide.preview.png");
    EXPECT_EQ(readImageHeader(dir / "rows/a/wide.preview.png").width, kPreviewWidth);
    EXPECT_EQ(readImageHeader(dir / "rows/a/wide.preview.png").height, 64);

    const Image reference = readImage(dir / im.thumbnails.reference);
    ASSERT_EQ(reference.width(), kThumbnailWidth);
    EXPECT_EQ(reference.height(), 120);
    EXPECT_NEAR(reference.at(0, 80, 60), 0.25f, 0.01f);  // a uniform image stays uniform
    // Each thumbnail pixel is a 4 × 4 block: the lone pixel (401, 233) lights block (100, 58)
    // whole, not at 1/16, and no other.
    const Image small = readImage(dir / im.thumbnails.diff);
    float elsewhere = 0.0f;
    for (int y = 0; y < small.height(); ++y)
        for (int x = 0; x < small.width(); ++x)
            if (x != 100 || y != 58) elsewhere = std::max(elsewhere, small.at(1, x, y));
    EXPECT_FLOAT_EQ(small.at(1, 100, 58), 1.0f);
    EXPECT_EQ(elsewhere, 0.0f);
    fs::remove_all(dir);
}

}  // namespace
}  // namespace stencilref::validate
