// compare under hostile input: a deadline stops it, files are read once and only in the channels
// used, converted copies keep metadata of dropped channels, huge finite values and NaN tests.

#include <sys/inotify.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "compare/compare.h"
#include "core/aov.h"
#include "core/deadline.h"
#include "core/error.h"
#include "core/image.h"
#include "tests/compare/support.h"
#include "tests/support/run_cli.h"

namespace stencilref::compare {
namespace {

namespace fs = std::filesystem;
using testing::setSrgb;
using testing::srgbImage;

fs::path scratch(const std::string& name) {
    return testing::scratchPath("compare_hardening_test", name);
}

Deadline passed() { return Deadline(Deadline::Clock::now() - std::chrono::seconds(1), 0.25); }

/// A pair that differs in a block of pixels, and a config naming the test "t.exr".
struct Pair {
    Image reference = srgbImage(64, 48, 0.5f, 0.5f, 0.5f);
    Image test = srgbImage(64, 48, 0.5f, 0.5f, 0.5f);
    Pair() {
        for (int y = 10; y < 20; ++y)
            for (int x = 10; x < 30; ++x) setSrgb(test, x, y, 0.9f, 0.2f, 0.1f);
    }
};

void expectOverTime(const std::function<void()>& work, const std::string& file) {
    try {
        work();
        FAIL() << "work past its deadline finished";
    } catch (const OverTimeError& e) {
        EXPECT_EQ(e.file(), file);
        EXPECT_EQ(e.message(), "over the time limit of 0.25 s");
    }
}

TEST(Deadline, APassedOneStopsCompareInMemoryInBandsAndFromFiles) {
    const Pair pair;
    CompareConfig config;
    config.testName = "t.exr";
    config.deadline = passed();
    expectOverTime([&] { (void)compare(pair.reference, pair.test, config); }, "t.exr");
    expectOverTime(
        [&] {
            BandComparison bands(headerOf(pair.reference), headerOf(pair.test), config);
            bands.addRows(pair.reference, pair.test, 0, pair.reference.height());
        },
        "t.exr");
    const fs::path a = scratch("deadline-a.exr"), b = scratch("deadline-b.exr");
    writeImage(pair.reference, a);
    writeImage(pair.test, b);
    expectOverTime([&] { (void)compareFiles(a, b, config); }, "t.exr");
    FileReadOptions keep;
    keep.keepImages = true;
    expectOverTime([&] { (void)compareFiles(a, b, config, keep); }, "t.exr");
}

TEST(Deadline, AFarOneChangesNothing) {
    const Pair pair;
    CompareConfig config;
    config.keepClassMap = true;
    const CompareResult plain = compare(pair.reference, pair.test, config);
    config.deadline = Deadline::after(3600.0);
    const CompareResult timed = compare(pair.reference, pair.test, config);
    EXPECT_EQ(timed.metrics.pixelsOverFail, plain.metrics.pixelsOverFail);
    EXPECT_EQ(timed.metrics.pixelsOverFail, 200u);  // the 20 × 10 block
    EXPECT_EQ(timed.metrics.rmse, plain.metrics.rmse);
    EXPECT_EQ(timed.metrics.maxError.value, plain.metrics.maxError.value);
    EXPECT_EQ(timed.classMap, plain.classMap);
    EXPECT_EQ(timed.reason, plain.reason);
}

/// How often `path` is opened while `work` runs (inotify's IN_OPEN events).
int opensOf(const fs::path& path, const std::function<void()>& work) {
    const int fd = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
    EXPECT_GE(fd, 0);
    EXPECT_GE(inotify_add_watch(fd, path.c_str(), IN_OPEN), 0);
    work();
    int opens = 0;
    alignas(inotify_event) char buffer[4096];
    for (ssize_t n; (n = read(fd, buffer, sizeof buffer)) > 0;)
        for (char* p = buffer; p < buffer + n;) {
            const auto* event = reinterpret_cast<const inotify_event*>(p);
            opens += (event->mask & IN_OPEN) != 0;
            p += sizeof(inotify_event) + event->len;
        }
    close(fd);
    return opens;
}

TEST(Files, AFailingPairIsReadNoMoreOftenThanAPassingOneAndGetsTheSameHints) {
    // Flipped: every row differs, and the hint says so. Read in bands, the pair's hints come
    // from what the band pass kept, not from a second read of both files.
    Image reference = srgbImage(48, 32, 0.1f, 0.1f, 0.1f);
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 48; ++x) setSrgb(reference, x, y, float(y) / 31.0f, 0.3f, 0.6f);
    Image flipped = reference;
    for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 48; ++x)
            for (std::size_t c = 0; c < 3; ++c) flipped.at(c, x, y) = reference.at(c, x, 31 - y);
    const fs::path ref = scratch("reads-ref.exr"), same = scratch("reads-same.exr"),
                   test = scratch("reads-flipped.exr");
    writeImage(reference, ref);
    writeImage(reference, same);
    writeImage(flipped, test);
    const CompareConfig config;
    FileComparison passing, failing;
    const int passingOpens = opensOf(ref, [&] { passing = compareFiles(ref, same, config); });
    const int failingOpens = opensOf(ref, [&] { failing = compareFiles(ref, test, config); });
    ASSERT_TRUE(passing.inBands);
    ASSERT_TRUE(failing.inBands);
    EXPECT_EQ(passing.result.status, Status::Pass);
    EXPECT_EQ(failing.result.status, Status::Fail);
    EXPECT_GT(passingOpens, 0);
    EXPECT_EQ(failingOpens, passingOpens);
    // The hints of the whole images, as compare() finds them.
    const CompareResult whole = compare(reference, flipped, config);
    ASSERT_FALSE(whole.hints.empty());
    EXPECT_NE(whole.hints.front().find("flipped vertically"), std::string::npos);
    EXPECT_EQ(failing.result.hints, whole.hints);
    EXPECT_EQ(failing.result.reason, whole.reason);
}

TEST(Files, OnlyTheChannelsTheComparisonUsesAreRead) {
    // 300 channels nobody compares beside the colour, Z and one asked-for channel.
    Image image = srgbImage(16, 8, 0.4f, 0.5f, 0.6f);
    for (int k = 0; k < 300; ++k) image.addChannel(fmt::format("junk.{:03}", k), float(k));
    image.addChannel(aov::kZ, 2.0f);
    image.addChannel("asked", 7.0f);
    const fs::path path = scratch("many-channels.exr");
    writeImage(image, path);

    ImageReader reader(path);
    reader.keepChannels([](const std::string& name) { return name == "asked"; });
    EXPECT_EQ(reader.channelNames(), (std::vector<std::string>{"R", "G", "B", "A", "asked"}));
    Image band = reader.makeBand(8);
    ASSERT_EQ(reader.readRows(0, band), 8);
    EXPECT_EQ(band.channelNames(), reader.channelNames());
    EXPECT_EQ(band.at(4, 3, 5), 7.0f);
    EXPECT_EQ(band.at(1, 3, 5), image.at(1, 3, 5));

    CompareConfig config;
    config.channels = {{"asked", 0.0}};
    for (const bool keep : {false, true}) {
        FileReadOptions options;
        options.keepImages = keep;
        const FileComparison c = compareFiles(path, path, config, options);
        EXPECT_EQ(c.reference.channels,
                  (std::vector<std::string>{"R", "G", "B", "A", aov::kZ, "asked"}));
        EXPECT_EQ(c.result.status, Status::Pass);
        ASSERT_EQ(c.result.channels.size(), 1u);
        if (keep) {
            EXPECT_EQ(c.referenceImage->channelNames(), c.reference.channels);
        }
    }
}

TEST(Metadata, LayersOfADroppedChannelAreSetAsideWithANoteAndOtherDisagreementStillRefused) {
    // What `oiiotool s.exr --ch R,G,B -o s.png` makes of a render: the PNG keeps the EXR's
    // stencilref metadata as text, `layers=on` included, without the shadowLayers channel.
    Image render = srgbImage(16, 8, 0.4f, 0.5f, 0.6f);
    render.metadata() = testing::renderMetadata("raster");
    render.metadata()[aov::kMetaLayers] = "on";
    render.addChannel(aov::kShadowLayers, 1.0f);
    const fs::path exr = scratch("layers.exr"), png = scratch("layers.png");
    writeImage(render, exr);
    fs::remove(png);
    const std::string command =
        fmt::format("oiiotool {} --ch R,G,B -o {} 2>&1", testing::shellWord(exr.string()),
                    testing::shellWord(png.string()));
    ASSERT_EQ(std::system(command.c_str()), 0) << command;
    ASSERT_EQ(readImage(png).metadata().at(aov::kMetaLayers), "on");  // kept, as the issue says

    // oiiotool stores the linear values as they are: the reference holds what the PNG decodes to.
    Image reference = readImage(png);
    reference.metadata() = testing::renderMetadata("raytrace");
    const fs::path ref = scratch("layers-ref.exr");
    writeImage(reference, ref);
    CompareConfig config;
    config.referenceName = ref.string();
    config.testName = png.string();
    const FileComparison c = compareFiles(ref, png, config);
    EXPECT_EQ(c.result.status, Status::Pass);
    bool noted = false;
    std::string notes;
    for (const std::string& note : c.result.notes) {
        noted = noted || (note.starts_with(png.string() + ": ") &&
                          note.find("layers is 'on'") != std::string::npos &&
                          note.find("compared as colour only") != std::string::npos);
        notes += note + "\n";
    }
    EXPECT_TRUE(noted) << notes;

    // The same copy from another scene is refused as before.
    reference.metadata()[aov::kMetaSceneHash] = "0abc";
    writeImage(reference, ref);
    EXPECT_THROW((void)compareFiles(ref, png, config), ForceableError);
    // A file that carries the channel its metadata denies still contradicts itself.
    Image denied = render;
    denied.metadata()[aov::kMetaLayers] = "off";
    EXPECT_THROW((void)compare(denied, denied, config), Error);
}

TEST(Metrics, OneHugeFiniteValueKeepsTheRmseFinite) {
    // Linear space: the difference of 3.4e38 and 0.5 is 3.4e38, whose square overflows a float.
    Image reference(8, 8, {0.5f, 0.5f, 0.5f});
    Image test = reference;
    test.at(0, 3, 3) = 3.4e38f;
    CompareConfig config;
    config.space = Space::Linear;
    const CompareResult r = compare(reference, test, config);
    // Of 64 pixels × 3 channels, one value differs by 3.4e38 − 0.5.
    const double d = double(3.4e38f) - 0.5;
    EXPECT_TRUE(std::isfinite(r.metrics.rmse)) << r.metrics.rmse;
    EXPECT_DOUBLE_EQ(r.metrics.rmse, std::sqrt(d * d / 192.0));
    EXPECT_DOUBLE_EQ(r.metrics.meanError, d / 192.0);
    EXPECT_EQ(r.metrics.pixelsOverFail, 1u);
    EXPECT_EQ(r.status, Status::Fail);

    // In sRGB, −3.4e38 encodes (12.92 × v) past float's range; the sums stay finite, at the
    // size the sRGB curve gives: |12.92 × −3.4e38 − S(0.5)| over 192 values.
    Image negative = reference;
    negative.at(1, 5, 2) = -3.4e38f;
    const CompareResult n = compare(reference, negative, CompareConfig{});
    const double s = 12.92 * double(3.4e38f) + (1.055 * std::pow(0.5, 1.0 / 2.4) - 0.055);
    EXPECT_TRUE(std::isfinite(n.metrics.rmse)) << n.metrics.rmse;
    EXPECT_NEAR(n.metrics.rmse / std::sqrt(s * s / 192.0), 1.0, 1e-6);
    EXPECT_EQ(n.status, Status::Fail);
}

TEST(Perceptual, AnAllNanTestIsNotComparableAndFails) {
    const Image reference = srgbImage(16, 8, 0.4f, 0.5f, 0.6f);
    Image test = reference;
    for (std::size_t c = 0; c < 3; ++c)
        for (float& v : test.channel(c)) v = std::numeric_limits<float>::quiet_NaN();
    const fs::path ref = scratch("nan-ref.exr"), tst = scratch("nan-test.exr");
    writeImage(reference, ref);
    writeImage(test, tst);
    CompareConfig config;
    config.perceptual = true;
    const CompareResult r = compare(reference, test, config);
    ASSERT_TRUE(r.perceptual);
    EXPECT_EQ(r.perceptual->nonfinitePixels, 128u);
    EXPECT_EQ(r.status, Status::Fail);
    const testing::CliRun run =
        testing::runCli("compare --perceptual " + testing::shellWord(ref.string()) + " " +
                        testing::shellWord(tst.string()));
    EXPECT_EQ(run.status, 1) << run.out;
    EXPECT_NE(run.out.find("perceptual (Yee, advisory): not comparable, all 128 pixels are NaN "
                           "or Inf"),
              std::string::npos)
        << run.out;
    EXPECT_EQ(run.out.find("0 pixels differ"), std::string::npos) << run.out;
}

TEST(Metadata, NumbersStoredAsNumbersAreComparedNotDropped) {
    // oiiotool's --attrib stores a number as an int or a float: a differing sceneHash or shadow
    // alpha stored so is refused as when it is text.
    Image reference = srgbImage(16, 8, 0.4f, 0.5f, 0.6f);
    reference.metadata() = testing::renderMetadata("raytrace", "0.5", "00ff");
    const fs::path ref = scratch("typed-ref.exr");
    writeImage(reference, ref);
    const auto retyped = [&](const std::string& name, const std::string& attribute) {
        const fs::path path = scratch(name);
        const std::string command =
            fmt::format("oiiotool {} --attrib {} -o {} 2>&1", testing::shellWord(ref.string()),
                        attribute, testing::shellWord(path.string()));
        EXPECT_EQ(std::system(command.c_str()), 0) << command;
        return path;
    };
    CompareConfig config;
    const fs::path hash = retyped("typed-hash.exr", "stencilref:sceneHash 255");
    EXPECT_EQ(readImage(hash).metadata().at(aov::kMetaSceneHash), "255");
    EXPECT_THROW((void)compareFiles(ref, hash, config), ForceableError);
    const fs::path alpha = retyped("typed-alpha.exr", "stencilref:shadowAlpha 0.25");
    EXPECT_EQ(readImage(alpha).metadata().at(aov::kMetaShadowAlpha), "0.25");
    EXPECT_THROW((void)compareFiles(ref, alpha, config), ForceableError);
    // The same value as a number is the same value.
    const fs::path same = retyped("typed-same.exr", "stencilref:shadowAlpha 0.5");
    EXPECT_EQ(compareFiles(ref, same, config).result.status, Status::Pass);
}

}  // namespace
}  // namespace stencilref::compare
