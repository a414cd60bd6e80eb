#pragma once
// Test support: reports as `stencilref validate` would make them, with realistic rows (a naive
// variant that leaks and double-blends, a scene that errored, a stencil row that passes), and the
// same with hostile strings in every field that comes from a scene file, file name or message.

#include <string>

#include "validate/report.h"

namespace stencilref::validate::testing {

/// A string meant to break out of HTML, a script, XML, CDATA and a Markdown table.
inline const std::string kHostile =
    "</script><img src=x onerror=alert(1)> \"q\" 'a' & ]]> | new\nline";

/// A row's images in `dir`, 640 × 480, with a diff map at ×10; the EXRs when `exrs`.
inline RowImages images(const std::string& dir, bool exrs) {
    RowImages i;
    i.reference = dir + "reference.png";
    i.test = dir + "test.png";
    i.diff = dir + "diff.png";
    i.classes = dir + "classes.png";
    if (exrs) {
        i.referenceExr = dir + "reference.exr";
        i.testExr = dir + "test.exr";
    }
    i.width = 640;
    i.height = 480;
    i.diffScale = 10.0;
    return i;
}

inline Row failingRow() {
    Row r;
    r.scene = "teapot";
    r.sceneFile = "scenes/teapot.json";
    r.set = 0;
    r.reference = "max depth 1, spp 1";
    r.variant = "naive";
    r.expected = "pass";
    r.status = RowStatus::Fail;
    r.verdict = "fail";
    r.reason = "4.21 % of pixels fail (budget 0.1 %): mirror_leak 9120, double_blend 3814";
    r.message = "unexpected classes: mirror_leak, double_blend";
    r.classes = {{"edge", 212, false, false, PixelBox{3, 40, 630, 470}},
                 {"mirror_leak", 9120, true, false, PixelBox{12, 200, 180, 330}},
                 {"double_blend", 3814, true, false, PixelBox{402, 233, 402, 233}}};
    r.metrics = {3.82, 181.0, 402, 233, 17.6, 23.2, 96.0, 307200, 13640, 13146};
    r.images = images("rows/teapot-0-naive/", true);
    r.commands = {"stencilref trace scenes/teapot.json --max-depth 1 -o ref.exr",
                  "stencilref raster scenes/teapot.json --variant naive -o test.exr",
                  "stencilref compare ref.exr test.exr --class-map classes.png"};
    r.seconds = 2.41;
    return r;
}

inline Row errorRow() {
    Row r;
    r.scene = "broken";
    r.sceneFile = "scenes/broken.json";
    r.reference = "max depth 1, spp 1";
    r.variant = "stencil";
    r.expected = "pass";
    r.status = RowStatus::Error;
    r.message = "scenes/broken.json: /objects/2/mesh/size: expected 3 positive numbers";
    r.commands = {"stencilref info scenes/broken.json"};
    r.seconds = 0.01;
    return r;
}

inline Row passingRow() {
    Row r = failingRow();
    r.scene = "demo";
    r.sceneFile = "scenes/demo.json";
    r.variant = "stencil";
    r.expected = "edge";
    r.status = RowStatus::Pass;
    r.verdict = "pass";
    r.reason = "0.02 % of pixels fail, all edge (budget 0.1 %)";
    r.message.clear();
    r.classes = {{"edge", 61, false, true, PixelBox{311, 120, 311, 120}}};
    r.metrics = {0.04, 12.0, 311, 120, 0.5, std::nullopt, 0.0, 307200, 61, 61};
    r.images = images("rows/demo-0-stencil/", false);
    r.seconds = 1.05;
    return r;
}

/// Three rows (fail, error, pass) sorted by scene file, two golden checks, every field set.
inline Report sampleReport() {
    Report report;
    report.settings = {
        "0.1.0", 1, false, "", {"scenes/broken.json", "scenes/demo.json", "scenes/teapot.json"}};
    report.environment = {
        "AMD EPYC 7B13 64-Core Processor",  "AVX2",  "3.13.5",     "22.3.6", "15.0.6",
        "llvmpipe (LLVM 15.0.6, 256 bits)", "2.4.7", "ci-runner-7"};
    report.rows = {errorRow(), passingRow(), failingRow()};
    report.goldens = {{"demo", 0, true, "", RowStatus::Pass, "", 0.42},
                      {"teapot", 0, false, "golden made on AVX512, this CPU runs AVX2",
                       RowStatus::Pass, "", 0.38}};
    report.startedAt = "2026-12-18T09:30:05";
    report.totalSeconds = 3.5;
    report.cpuSeconds = 6.2;
    report.slowestScene = "teapot";
    report.slowestSeconds = 2.41;
    return report;
}

/// sampleReport() with kHostile in every string a scene file, file name or message gives.
inline Report hostileReport() {
    Report report = sampleReport();
    for (Row& row : report.rows) {
        row.scene += kHostile;
        row.sceneFile += kHostile;
        row.reference += kHostile;
        row.variant += kHostile;
        row.expected += kHostile;
        row.reason += kHostile;
        row.message += kHostile;
        for (ClassCount& c : row.classes) c.name += kHostile;
        for (std::string& command : row.commands) command += kHostile;
        if (!row.images.diff.empty()) row.images.diff += "\"><script>alert(1)</script>.png";
    }
    for (GoldenCheck& golden : report.goldens) {
        golden.scene += kHostile;
        golden.why += kHostile;
        golden.message += kHostile;
    }
    report.settings.toolVersion += kHostile;
    report.environment.cpu += kHostile;
    report.environment.hostname += kHostile;
    report.slowestScene += kHostile;
    return report;
}

}  // namespace stencilref::validate::testing
