#include "fuzz/harness.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "compare/compare.h"
#include "core/error.h"
#include "core/image.h"
#include "scenes/meshes.h"
#include "scenes/scenes.h"
#include "validate/merge_files.h"
#include "validate/report.h"
#include "validate/selection.h"

namespace stencilref::fuzz {

namespace {

/// The folder of this process's scratch files (created once, under the system's temp folder).
const std::filesystem::path& scratchDir() {
    static const std::filesystem::path dir = [] {
        std::filesystem::path d = std::filesystem::temp_directory_path() /
                                  ("stencilref-fuzz-" + std::to_string(::getpid()));
        std::filesystem::create_directories(d);
        return d;
    }();
    return dir;
}

/// The harness's own failure, or a broken invariant of the code under test: a finding either
/// way, reported as libFuzzer reports a crash.
[[noreturn]] void fail(const std::string& why) {
    std::fprintf(stderr, "fuzz harness: %s\n", why.c_str());
    std::abort();
}

/// Writes the bytes to scratchDir()/name (replacing it) and returns its path.
std::filesystem::path writeScratch(const std::string& name, Input bytes) {
    const std::filesystem::path path = scratchDir() / name;
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    out.close();
    if (!out) fail("cannot write " + path.string());
    return path;
}

/// Writes image bytes to scratchDir()/<stem>.exr when they start with OpenEXR's magic number,
/// else to <stem>.png (OpenImageIO tries its other readers on a file its PNG reader refuses, as
/// it does for a texture of the wrong extension).
std::filesystem::path writeImageScratch(const std::string& stem, Input bytes) {
    const bool exr = bytes.size() >= kExrMagic.size() &&
                     std::equal(kExrMagic.begin(), kExrMagic.end(), bytes.begin());
    return writeScratch(stem + (exr ? ".exr" : ".png"), bytes);
}

bool sameBytes(double a, double b) {
    return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b);
}

/// Checks BandComparison's promise: what compare() gives for a reference without the AOVs.
void checkBandsAgree(const compare::CompareResult& bands, const compare::CompareResult& whole) {
    const compare::Metrics& b = bands.metrics;
    const compare::Metrics& w = whole.metrics;
    const bool agree =
        bands.status == whole.status && bands.reason == whole.reason && b.pixels == w.pixels &&
        b.finitePixels == w.finitePixels && b.pixelsOverWarn == w.pixelsOverWarn &&
        b.pixelsOverFail == w.pixelsOverFail && b.nonfinitePixels == w.nonfinitePixels &&
        sameBytes(b.meanError, w.meanError) && sameBytes(b.rmse, w.rmse) &&
        sameBytes(b.maxError.value, w.maxError.value) && sameBytes(b.p50, w.p50) &&
        sameBytes(b.p95, w.p95) && sameBytes(b.p99, w.p99) && bands.classMap == whole.classMap;
    if (!agree)
        fail("the comparison in bands differs from compare(): " +
             std::string(compare::statusName(bands.status)) + " (" + bands.reason + ") vs. " +
             compare::statusName(whole.status) + " (" + whole.reason + ")");
}

}  // namespace

void runScene(Input input) {
    const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
    scenes::LoadOptions options;
    options.memoryLimit = 256ull << 20;  // meshes and textures larger than this are refused
    try {
        const scenes::Scene scene =
            scenes::parseScene(text, STENCILREF_FUZZ_SCENES_DIR "/fuzz.json", options);
        (void)scene.triangleCount();
    } catch (const Error&) {
    }
}

void runObj(Input input) {
    const std::filesystem::path path = writeScratch("mesh.obj", input);
    try {
        const scenes::Mesh mesh = scenes::loadObj(path, "fuzz.json", "/objects/0/mesh");
        (void)mesh.triangleCount();
    } catch (const Error&) {
    }
}

void runImage(Input input) {
    const std::filesystem::path path = writeImageScratch("image", input);
    try {
        (void)readImageHeader(path, "texture");
    } catch (const Error&) {
    }
    try {
        const Image image = readImage(path, 512, "texture");
        (void)image.pixelCount();
    } catch (const Error&) {
    }
}

void runReport(Input input) {
    const std::filesystem::path path = writeScratch("report.json", input);
    try {
        const validate::Report report = validate::readReportJson(path);
        (void)report.rows.size();
    } catch (const Error&) {
    }
}

void runMerge(Input input) {
    namespace fs = std::filesystem;
    const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
    const fs::path root = scratchDir() / "merge";
    const fs::path shard = root / "shard", out = root / "out", outside = root / "outside";
    std::error_code ec;
    fs::remove_all(root, ec);
    fs::create_directories(shard);
    fs::create_directories(out);
    fs::create_directories(outside);
    std::ofstream(outside / "secret") << "secret";
    // Records split by NUL: report.json's text, then `PATH\nCONTENT` files of the shard, or
    // `@PATH\nTARGET` symbolic links. The harness itself writes only paths without '..'.
    std::size_t start = 0;
    for (int record = 0; start <= text.size(); ++record) {
        const std::size_t end = std::min(text.find('\0', start), text.size());
        const std::string_view part = text.substr(start, end - start);
        start = end + 1;
        if (record == 0) {
            std::ofstream(shard / "report.json", std::ios::binary) << part;
            continue;
        }
        const std::size_t newline = part.find('\n');
        if (newline == std::string_view::npos || newline == 0) continue;
        const bool link = part[0] == '@';
        const std::string name(part.substr(link ? 1 : 0, newline - (link ? 1 : 0)));
        if (name.empty() || name[0] == '/' || name.find("..") != std::string::npos) continue;
        const fs::path path = shard / name;
        fs::create_directories(path.parent_path(), ec);
        if (link)
            fs::create_symlink(std::string(part.substr(newline + 1)), path, ec);
        else
            std::ofstream(path, std::ios::binary) << part.substr(newline + 1);
    }
    try {
        const std::vector<validate::Report> shards = {validate::readShardReport(shard)};
        const validate::Report merged = validate::mergeReports(shards);
        validate::copyShardFiles(shards, {shard}, out);
        (void)merged.rows.size();
    } catch (const Error&) {
    }
    // Whatever the shard said: nothing outside `out` was written, and `out` holds only regular
    // files and folders.
    std::size_t outsideFiles = 0;
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(outside)) {
        (void)entry;
        ++outsideFiles;
    }
    if (outsideFiles != 1) fail("merge wrote outside its --out folder");
    for (const fs::directory_entry& entry : fs::directory_iterator(root))
        if (entry.path() != shard && entry.path() != out && entry.path() != outside)
            fail("merge wrote beside its --out folder: " + entry.path().string());
    for (const fs::directory_entry& entry : fs::recursive_directory_iterator(out)) {
        const fs::file_status status = entry.symlink_status();
        if (!fs::is_regular_file(status) && !fs::is_directory(status))
            fail("merge made something other than a file or folder: " + entry.path().string());
    }
}

void runGlob(Input input) {
    const std::string_view text(reinterpret_cast<const char*>(input.data()), input.size());
    const std::size_t split = std::min(text.find('\0'), text.size());
    const std::string_view pattern = text.substr(0, split);
    const std::string_view name = split < text.size() ? text.substr(split + 1) : std::string_view();
    try {
        validate::checkGlob("--only", pattern);
    } catch (const Error&) {
    }
    const bool matches = validate::globMatch(pattern, name);
    // Identities that hold for any glob: a literal name matches itself, and "*" + pattern
    // matches whatever pattern matches.
    if (matches && pattern.size() < validate::kMaxGlobLength &&
        !validate::globMatch("*" + std::string(pattern), name))
        fail("*PATTERN missed a name that PATTERN matched");
}

void runCompare(Input input) {
    constexpr int kMaxSide = 64;
    // Bands smaller than the seeds' 12 rows, so that a pair takes several, the last one short.
    constexpr int kBandRows = 5;
    if (input.size() < 4) return;
    const std::uint32_t length = std::uint32_t(input[0]) | std::uint32_t(input[1]) << 8 |
                                 std::uint32_t(input[2]) << 16 | std::uint32_t(input[3]) << 24;
    const Input images = input.subspan(4);
    const std::size_t split = std::size_t(length) % (images.size() + 1);
    const std::filesystem::path refPath = writeImageScratch("reference", images.first(split));
    const std::filesystem::path testPath = writeImageScratch("test", images.subspan(split));

    compare::CompareConfig config;
    config.threads = 1;          // the result is the same whatever the count
    config.keepClassMap = true;  // as `--class FILE` asks, for makeClassMap
    config.referenceName = refPath.string();
    config.testName = testPath.string();
    try {
        // As the CLI with maps: whole, every pair.
        compare::FileReadOptions read;
        read.maxSide = kMaxSide;
        read.bandRows = kBandRows;
        read.keepImages = true;
        const compare::FileComparison whole =
            compare::compareFiles(refPath, testPath, config, read);
        if (whole.inBands) fail("images kept for the maps, yet compared in bands");
        // Finite values have finite sums: one finite 3.4e38 once made the RMSE inf.
        const compare::Metrics& m = whole.result.metrics;
        if (m.finitePixels > 0 && !(std::isfinite(m.rmse) && std::isfinite(m.meanError)))
            fail("finite pixels gave a non-finite RMSE or mean error");
        // As the CLI without maps: in bands when the reference cannot be diagnosed, which must
        // agree with the whole comparison.
        if (!compare::canDiagnose(whole.reference.channels)) {
            read.keepImages = false;
            const compare::FileComparison bands =
                compare::compareFiles(refPath, testPath, config, read);
            if (!bands.inBands) fail("a pair without the AOVs was not compared in bands");
            checkBandsAgree(bands.result, whole.result);
        }
        (void)compare::makeDiffMap(*whole.referenceImage, *whole.testImage, config, 1.0);
        (void)compare::makeClassMap(*whole.referenceImage, whole.result);
    } catch (const Error&) {
    }
}

std::span<const Harness> harnesses() {
    static constexpr Harness kHarnesses[] = {
        {"scene", runScene},     {"obj", runObj},     {"image", runImage}, {"report", runReport},
        {"compare", runCompare}, {"merge", runMerge}, {"glob", runGlob},
    };
    return kHarnesses;
}

}  // namespace stencilref::fuzz
