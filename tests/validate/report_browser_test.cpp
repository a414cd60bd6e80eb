// The page in a real browser: the report writer's page for a report of hostile strings and for an
// all-pass report with breakages caught as expected, driven in headless Chromium through
// chromedriver by tests/validate/report_page_test.py (Selenium). The script filters, zooms,
// pans, steps with j/k, goes Back, tabs round the detail view and measures the layout; it prints
// one line per check. Skipped where Chromium, chromedriver or python3-selenium is missing.

#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "core/image.h"
#include "tests/validate/sample_report.h"
#include "validate/report.h"

namespace stencilref::validate {
namespace {

namespace fs = std::filesystem;

bool runs(const std::string& command) {
    return std::system((command + " >/dev/null 2>&1").c_str()) == 0;
}

/// A Python 3 that has Selenium (Debian's python3-selenium is in the system Python, which a
/// python3 earlier on PATH may not be), or empty.
std::string findPython() {
    for (const char* python : {"python3", "/usr/bin/python3"})
        if (runs(std::string(python) + " -c 'import selenium'")) return python;
    return {};
}

/// A 640 × 480 picture: a gradient (`base` its brightness), with, when `marked`, a 6 × 4 square
/// of `mark` at (400, 231) — around the sample row's worst pixel (402, 233).
Image picture(float base, const std::array<float, 3>& mark, bool marked) {
    Image image(640, 480);
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const bool inMark = marked && x >= 400 && x < 406 && y >= 231 && y < 235;
            for (std::size_t c = 0; c < 3; ++c)
                image.at(c, x, y) = inMark ? mark[c] : base * float(x + y) / 1120.0f;
        }
    return image;
}

void writeRowImages(const fs::path& dir, const RowImages& images) {
    const auto write = [&](const std::string& path, const Image& image) {
        if (path.empty() || fs::exists(dir / path)) return;
        fs::create_directories((dir / path).parent_path());
        writeImage(image, dir / path);
    };
    write(images.reference, picture(1.0f, {}, false));
    write(images.test, picture(1.0f, {0.0f, 1.0f, 1.0f}, true));
    write(images.diff, picture(0.0f, {1.0f, 1.0f, 0.0f}, true));
    write(images.classes, picture(0.2f, {0.0f, 1.0f, 1.0f}, true));
}

/// An all-pass report of 40 rows: three in four are breakages caught as expected (compare
/// fails them, the scene expects it), the others plain passes. Every row shows the same images.
Report caughtReport() {
    Report report = testing::sampleReport();
    report.rows.clear();
    report.goldens.clear();
    for (int k = 0; k < 40; ++k) {
        Row row = testing::failingRow();
        row.scene = "scene-" + std::to_string(100 + k);
        row.sceneFile = "scenes/" + row.scene + ".json";
        row.images = testing::images("rows/common/", true);
        row.status = RowStatus::Pass;
        if (k % 4 == 3) {
            row.expected = "pass";
            row.verdict = "pass";
            row.reason = "no pixel fails";
            row.classes.clear();
        } else {
            row.expected = "mirror_leak, double_blend";
            for (ClassCount& c : row.classes) c.expected = c.name != "edge";
        }
        row.message.clear();
        report.rows.push_back(row);
    }
    return report;
}

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(ReportBrowser, PageWorksInChromium) {
    if (!runs("command -v chromium") || !runs("command -v chromedriver"))
        GTEST_SKIP() << "chromium or chromedriver is not installed: the page is not run";
    const std::string python = findPython();
    if (python.empty()) GTEST_SKIP() << "python3-selenium is not installed: the page is not run";

    const fs::path root =
        fs::temp_directory_path() / ("stencilref-report-browser-" + std::to_string(::getpid()));
    fs::remove_all(root);
    const fs::path hostile = root / "hostile", caught = root / "caught";
    for (const auto& [dir, report] :
         {std::pair{hostile, testing::hostileReport()}, std::pair{caught, caughtReport()}}) {
        fs::create_directories(dir);
        for (const Row& row : report.rows) writeRowImages(dir, row.images);
        writeReport(report, dir);
    }

    const fs::path log = root / "page-test.log";
    const std::string command =
        "timeout 240 " + python +
        " '" STENCILREF_SOURCE_DIR "/tests/validate/report_page_test.py' '" + hostile.string() +
        "' '" + caught.string() + "' > '" + log.string() + "' 2>&1";
    const int rc = std::system(command.c_str());
    const std::string out = readFile(log);
    EXPECT_EQ(rc, 0) << out;
    // The script's checks, each named here so that none can silently go missing.
    for (const char* check : {"ok rows",           "ok hostile-text",        "ok image-urls",
                              "ok chips",          "ok error-row",           "ok filter",
                              "ok count-filter",   "ok sticky-header",       "ok back-forward",
                              "ok focus-trap",     "ok zoom-at-cursor",      "ok drag-pans",
                              "ok pan-every-edge", "ok flip-zoom-left-edge", "ok worst-pixel",
                              "ok next-region",    "ok diff-gain",           "ok keys-after-slider",
                              "ok enter-on-cmds",  "ok wheel-stays",         "ok jk-caught",
                              "ok caught-rows",    "ok layout-1280",         "ok layout-800",
                              "ok detail-1440",    "ok detail-2560",         "ok windowed-rows",
                              "ok jk-scrolls",     "ok filter-and-back"})
        EXPECT_NE(out.find(std::string(check) + "\n"), std::string::npos) << check << "\n" << out;
    if (!HasFailure() && !std::getenv("STENCILREF_KEEP_PAGE_TEST")) fs::remove_all(root);
}

}  // namespace
}  // namespace stencilref::validate
