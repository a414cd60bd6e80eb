// The page in a real browser: headless Chromium opens index.html from file:// with `#selftest`,
// the page's script opens the first row's detail view and flips reference and test, and writes
// what it saw into the DOM, which Chromium dumps. Skipped where Chromium is not installed.

#include <unistd.h>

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

/// The Chromium executable on PATH, or empty.
std::string findChromium() {
    for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
        const std::string probe = std::string("command -v ") + name + " >/dev/null 2>&1";
        if (std::system(probe.c_str()) == 0) return name;
    }
    return {};
}

/// A small image: a gradient, with a square of `mark` (the test's artifact) when given.
Image tinyImage(float base, const std::array<float, 3>& mark, bool marked) {
    Image image(24, 16);
    for (int y = 0; y < image.height(); ++y)
        for (int x = 0; x < image.width(); ++x) {
            const bool inMark = marked && x >= 8 && x < 14 && y >= 4 && y < 10;
            for (std::size_t c = 0; c < 3; ++c)
                image.at(c, x, y) = inMark ? mark[c] : base * float(x + y) / 40.0f;
        }
    return image;
}

void writeRowImages(const fs::path& dir, const RowImages& images) {
    const auto write = [&](const std::string& path, const Image& image) {
        if (path.empty()) return;
        fs::create_directories((dir / path).parent_path());
        writeImage(image, dir / path);
    };
    write(images.reference, tinyImage(1.0f, {}, false));
    write(images.test, tinyImage(1.0f, {0.0f, 1.0f, 1.0f}, true));
    write(images.diff, tinyImage(0.0f, {1.0f, 1.0f, 0.0f}, true));
    write(images.classes, tinyImage(0.2f, {0.0f, 1.0f, 1.0f}, true));
}

std::string readFile(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

std::size_t occurrences(const std::string& text, const std::string& what) {
    std::size_t n = 0;
    for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
        ++n;
    return n;
}

TEST(ReportBrowser, SelfTestRendersEveryRowAndFlips) {
    const std::string chromium = findChromium();
    if (chromium.empty())
        GTEST_SKIP() << "chromium is not installed: the page is not run in a browser";
    const fs::path dir =
        fs::temp_directory_path() / ("stencilref-report-browser-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir);
    Report report = testing::sampleReport();
    report.rows[1].scene += testing::kHostile;  // must show as text, not become an element
    for (const Row& row : report.rows) writeRowImages(dir, row.images);
    writeReport(report, dir);

    const fs::path dump = dir / "dom.html";
    const std::string command =
        "timeout 90 " + chromium +
        " --headless --no-sandbox --disable-gpu --no-first-run --disable-background-networking"
        " --disable-dev-shm-usage --user-data-dir='" +
        (dir / "profile").string() + "' --virtual-time-budget=5000 --dump-dom 'file://" +
        (dir / "index.html").string() + "#selftest' > '" + dump.string() + "' 2> '" +
        (dir / "chromium.log").string() + "'";
    ASSERT_EQ(std::system(command.c_str()), 0) << command << "\n" << readFile(dir / "chromium.log");
    const std::string dom = readFile(dump);
    EXPECT_NE(dom.find("<pre id=\"selftest\">rows=3/3 detail=ok flip=ok swipe=ok side=4</pre>"),
              std::string::npos)
        << dom.substr(std::min(dom.size(), dom.rfind("<pre")));
    EXPECT_EQ(occurrences(dom, "<tr class=\"row "), 3u);
    EXPECT_EQ(occurrences(dom, "<img src=\"x\""), 0u);
    EXPECT_EQ(occurrences(dom, "onerror=\""), 0u);
    EXPECT_NE(dom.find("&lt;/script&gt;&lt;img src=x onerror=alert(1)&gt;"), std::string::npos);
    fs::remove_all(dir);
}

}  // namespace
}  // namespace stencilref::validate
