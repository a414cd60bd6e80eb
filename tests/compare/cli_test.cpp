// `stencilref compare` as a user meets it: the exit code is the verdict, one verdict line on
// stdout, the JSON schema, the maps, and exit 2 with the file named for every kind of bad input.

#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/image.h"
#include "tests/compare/support.h"
#include "tests/support/run_cli.h"

namespace stencilref {
namespace {

using testing::CliRun;
using testing::setSrgb;
using testing::srgbImage;

constexpr float kStep = 1.0f / 255.0f;

std::string scratch(const std::string& name) {
    return testing::scratchPath("compare_cli_test", name).string();
}

std::string quoted(const std::string& path) { return "'" + path + "'"; }

/// Writes `image` to the scratch folder and gives its path.
std::string save(const Image& image, const std::string& name) {
    const std::string path = scratch(name);
    writeImage(image, path);
    return path;
}

/// The last line of `text` (without its newline).
std::string lastLine(const std::string& text) {
    std::string trimmed = text;
    while (!trimmed.empty() && trimmed.back() == '\n') trimmed.pop_back();
    const std::size_t nl = trimmed.rfind('\n');
    return nl == std::string::npos ? trimmed : trimmed.substr(nl + 1);
}

CliRun compareCli(const std::string& ref, const std::string& test, const std::string& flags = "") {
    return testing::runCli("compare " + quoted(ref) + " " + quoted(test) + " " + flags);
}

TEST(CompareCli, IdenticalImagesPassWithExitZero) {
    const std::string a = save(srgbImage(32, 16, 0.2f, 0.4f, 0.6f), "same.exr");
    const CliRun r = compareCli(a, a);
    EXPECT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(lastLine(r.out).rfind("PASS: ", 0), 0u) << r.out;
    EXPECT_NE(r.out.find("mean error 0, max 0"), std::string::npos) << r.out;
}

TEST(CompareCli, AWarningExitsZeroUnlessWarningsFail) {
    const Image ref = srgbImage(32, 16, 0.2f, 0.4f, 0.6f);
    Image test = ref;
    setSrgb(test, 3, 3, 0.2f, 0.4f + 2 * kStep, 0.6f);
    const std::string a = save(ref, "warn_ref.exr"), b = save(test, "warn_test.exr");
    const CliRun warn = compareCli(a, b, "--quiet");
    EXPECT_EQ(warn.status, 0) << warn.out;
    EXPECT_EQ(warn.out, "WARN: 1 pixel over the warn threshold 1/255\n");
    const CliRun strict = compareCli(a, b, "--quiet --warn-as-error");
    EXPECT_EQ(strict.status, 1) << strict.out;
    EXPECT_EQ(strict.out.rfind("FAIL: ", 0), 0u) << strict.out;
}

TEST(CompareCli, AFailingPixelExitsOneAndTheReportNamesIt) {
    const Image ref = srgbImage(32, 16, 0.2f, 0.4f, 0.6f);
    Image test = ref;
    setSrgb(test, 7, 5, 0.2f, 0.4f, 0.6f + 9 * kStep);
    const CliRun r = compareCli(save(ref, "fail_ref.exr"), save(test, "fail_test.exr"));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("at (7, 5) B"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 over fail 3/255"), std::string::npos) << r.out;
    EXPECT_EQ(lastLine(r.out), "FAIL: pixels: 1 over the fail threshold 3/255");
}

TEST(CompareCli, JsonFollowsTheDocumentedSchema) {
    const Image ref = srgbImage(20, 10, 0.5f, 0.5f, 0.5f);
    Image test = ref;
    for (int x = 0; x < 4; ++x) setSrgb(test, x, 2, 0.5f + 6 * kStep, 0.5f, 0.5f);
    const CliRun r = compareCli(save(ref, "json_ref.exr"), save(test, "json_test.png"), "--json -");
    ASSERT_EQ(r.status, 1) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["schema"], "stencilref-compare");
    EXPECT_EQ(j["version"], 1);
    EXPECT_EQ(j["reference"]["width"], 20);
    EXPECT_EQ(j["test"]["provenanceKnown"], false);
    EXPECT_EQ(j["settings"]["space"], "srgb");
    EXPECT_EQ(j["settings"]["failThreshold"], 3.0);
    EXPECT_EQ(j["settings"]["failPercent"], 0.0);
    EXPECT_EQ(j["metrics"]["pixelsOverFail"], 4);
    EXPECT_EQ(j["metrics"]["maxError"]["channel"], "R");
    EXPECT_EQ(j["metrics"]["maxError"]["x"], 0);
    EXPECT_EQ(j["metrics"]["maxError"]["y"], 2);
    EXPECT_TRUE(j["metrics"]["percentiles"].contains("p99"));
    EXPECT_TRUE(j["diagnosis"].is_null());
    EXPECT_EQ(j["legend"].size(), std::size_t(compare::kClassCount));
    EXPECT_EQ(j["legend"][2]["class"], "mirror_leak");
    EXPECT_EQ(j["verdict"]["status"], "fail");
    EXPECT_EQ(j["verdict"]["exitCode"], 1);
}

TEST(CompareCli, JsonFileIsWrittenAndStdoutKeepsTheVerdictLine) {
    const std::string a = save(srgbImage(8, 8, 0.1f, 0.2f, 0.3f), "jf.exr");
    const std::string json = scratch("jf.json");
    std::filesystem::remove(json);
    const CliRun r = compareCli(a, a, "--quiet --json " + quoted(json));
    EXPECT_EQ(r.status, 0);
    EXPECT_EQ(r.out.rfind("PASS: ", 0), 0u) << r.out;
    std::ifstream in(json);
    EXPECT_EQ(nlohmann::json::parse(in)["verdict"]["status"], "pass");
}

TEST(CompareCli, DiffMapIsTheScaledDifferenceAsAHeatMap) {
    const Image ref = srgbImage(16, 8, 0.5f, 0.5f, 0.5f);
    Image test = ref;
    // 17/255 × 5 = 1/3 of full scale: pure red on the heat map's ramp.
    setSrgb(test, 4, 4, 0.5f, 0.5f + 17 * kStep, 0.5f);
    const std::string map = scratch("diff.png");
    const CliRun r = compareCli(save(ref, "dm_ref.exr"), save(test, "dm_test.exr"),
                                "--quiet --diff-scale 5 --diff-map " + quoted(map));
    ASSERT_EQ(r.status, 1) << r.out;
    const Image m = readImage(map);
    EXPECT_NEAR(linearToSrgb(m.at(0, 4, 4)), 1.0f, 1.5f * kStep);
    EXPECT_NEAR(linearToSrgb(m.at(1, 4, 4)), 0.0f, 1.5f * kStep);
    EXPECT_EQ(m.at(0, 0, 0), 0.0f);  // no difference: black
}

TEST(CompareCli, ClassMapShowsFailingPixelsInTheirClassColour) {
    const Image ref = srgbImage(16, 8, 0.5f, 0.5f, 0.5f);
    Image test = ref;
    setSrgb(test, 2, 6, 0.9f, 0.5f, 0.5f);
    const std::string map = scratch("classes.png");
    const CliRun r = compareCli(save(ref, "cm_ref.exr"), save(test, "cm_test.exr"),
                                "--quiet --class-map " + quoted(map));
    ASSERT_EQ(r.status, 1) << r.out;
    const Image m = readImage(map);
    // Without AOVs every failing pixel is `other`: white.
    for (std::size_t c = 0; c < 3; ++c) EXPECT_NEAR(linearToSrgb(m.at(c, 2, 6)), 1.0f, 1e-3f);
    EXPECT_LT(linearToSrgb(m.at(0, 1, 6)), 0.5f);  // passing pixels are dimmed grey
}

TEST(CompareCli, ReadingInBandsGivesTheSameResultAsWholeImages) {
    // Without AOVs and maps the pair is compared as it is read; asking for a map reads both
    // whole. The figures must not depend on that.
    Image ref(40, 300), test(40, 300);
    for (std::size_t c = 0; c < 3; ++c)
        for (std::size_t i = 0; i < ref.pixelCount(); ++i) {
            // At most 100/110 + 0.03 < 1: no value is clamped by the sRGB comparison.
            ref.channel(c)[i] = float((i * 7 + c) % 101) / 110.0f;
            test.channel(c)[i] = ref.channel(c)[i] + (i % 13 == 0 ? 0.03f : 0.0f);
        }
    const std::string a = save(ref, "bands_ref.exr"), b = save(test, "bands_test.exr");
    const CliRun streamed = compareCli(a, b, "--json -");
    const CliRun whole =
        compareCli(a, b, "--json - --class-map " + quoted(scratch("bands_classes.png")));
    ASSERT_EQ(streamed.status, 1) << streamed.out;
    ASSERT_EQ(whole.status, 1) << whole.out;
    const nlohmann::json js = nlohmann::json::parse(streamed.out);
    const nlohmann::json jw = nlohmann::json::parse(whole.out);
    EXPECT_EQ(js["metrics"], jw["metrics"]);
    EXPECT_EQ(js["verdict"], jw["verdict"]);
    EXPECT_EQ(js["metrics"]["pixelsOverFail"].get<int>(), 0 + (12000 + 12) / 13);
}

TEST(CompareCli, HelpListsEveryFlagWithItsDefault) {
    const CliRun r = testing::runCli("compare --help");
    EXPECT_EQ(r.status, 0);
    for (const char* flag :
         {"--json", "--diff-map", "--diff-scale", "--class-map", "--fail", "--warn",
          "--fail-percent", "--edge-radius", "--edge-budget", "--channels", "--space",
          "--perceptual", "--warn-as-error", "--threads", "--quiet", "--force"})
        EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
    for (const char* dflt : {"=10", "=3", "=1", "=0.5", "=srgb", "=0", "default: 0.1"})
        EXPECT_NE(r.out.find(dflt), std::string::npos) << dflt;
}

TEST(CompareCli, BenchCompareRunsBothToolsAndEndsWithTheRatio) {
    // A tiny frame, one run: the benchmark's plumbing, not its figures.
    const CliRun r = testing::runCli("bench compare --width 64 --height 64 --repeat 1");
    ASSERT_EQ(r.status, 0) << r.out;
    for (const char* series :
         {"idiff ", "ours generic", "ours diagnosis + maps", "idiff -p", "ours --perceptual"})
        EXPECT_NE(r.out.find(series), std::string::npos) << series;
    EXPECT_EQ(lastLine(r.out).rfind("ratio ours / idiff, generic comparison, whole process: ", 0),
              0u)
        << r.out;
}

// ---------------------------------------------------------------------------------------------
// Bad input: exit 2, one error line that names the file.

TEST(CompareCliBadInput, AMissingFileIsNamed) {
    const std::string a = save(Image(4, 4), "exists.exr");
    const CliRun r = compareCli(a, "no-such-image.exr");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "stencilref: error: no-such-image.exr: cannot read image: no such file\n");
}

TEST(CompareCliBadInput, ATruncatedExrIsNamed) {
    const std::string whole = save(srgbImage(64, 64, 0.3f, 0.3f, 0.3f), "whole.exr");
    const std::string cut = scratch("truncated.exr");
    {
        std::ifstream in(whole, std::ios::binary);
        const std::string bytes((std::istreambuf_iterator<char>(in)), {});
        std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() / 2);
    }
    const CliRun r = compareCli(whole, cut);
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(r.out.rfind("stencilref: error: " + cut + ": cannot read image", 0), 0u) << r.out;
}

TEST(CompareCliBadInput, ACorruptPngIsNamed) {
    const std::string ref = save(Image(4, 4), "png_ref.exr");
    const std::string bad = scratch("corrupt.png");
    std::ofstream(bad, std::ios::binary) << "\x89PNG\r\n\x1a\n this is not a PNG";
    const CliRun r = compareCli(ref, bad);
    EXPECT_EQ(r.status, 2) << r.out;
    // libpng prints its own line first; ours is the last.
    EXPECT_EQ(lastLine(r.out).rfind("stencilref: error: " + bad + ": cannot read image", 0), 0u)
        << r.out;
}

TEST(CompareCliBadInput, DifferentSizesNameBothSizes) {
    const std::string a = save(Image(8, 6), "size_a.exr"), b = save(Image(6, 8), "size_b.exr");
    const CliRun r = compareCli(a, b);
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "stencilref: error: " + b + ": the image is 6×8 but " + a +
                         " is 8×6: sizes must match\n");
}

TEST(CompareCliBadInput, AMissingChannelIsNamed) {
    Image test(4, 4);
    test.addChannel(aov::kStencil);
    const std::string a = save(Image(4, 4), "ch_ref.exr"), b = save(test, "ch_test.exr");
    const CliRun r = compareCli(a, b, "--channels stencil");
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out.rfind("stencilref: error: " + a + ": the image has no channel 'stencil'", 0),
              0u)
        << r.out;
}

TEST(CompareCliBadInput, MetadataThatContradictsItselfIsNamed) {
    Image ref(4, 4), test(4, 4);
    ref.metadata() = testing::renderMetadata("raytrace");
    test.metadata() = testing::renderMetadata("raster");
    test.metadata()[aov::kMetaMaxDepth] = "deep";
    const std::string a = save(ref, "md_ref.exr"), b = save(test, "md_test.exr");
    const CliRun r = compareCli(a, b);
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(r.out, "stencilref: error: " + b +
                         ": metadata contradicts itself: maxDepth is 'deep', not a non-negative "
                         "integer\n");
}

TEST(CompareCliBadInput, DifferentSamplingIsRefused) {
    Image ref(4, 4), test(4, 4);
    ref.metadata() = testing::renderMetadata("raytrace");
    test.metadata() = testing::renderMetadata("raster");
    test.metadata()[aov::kMetaSpp] = "2";
    test.metadata()[aov::kMetaOffsets] = "0.5,0.5;0.25,0.75";
    const CliRun r = compareCli(save(ref, "spp_ref.exr"), save(test, "spp_test.exr"), "--force");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.out.find("spp_test.exr: sampling differs"), std::string::npos) << r.out;
}

TEST(CompareCliBadInput, ABadToleranceIsAUsageError) {
    const std::string a = save(Image(4, 4), "tol.exr");
    const CliRun r = compareCli(a, a, "--channels objectId:lots");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.out.find("tolerance 'lots' of objectId"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace stencilref
