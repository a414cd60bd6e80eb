#pragma once
/// The validation report: what `stencilref validate` found, one row per scene × expectation set ×
/// variant, and the files it is written as (index.html, report.json, junit.xml, summary.md).
/// `stencilref merge` reads report.json files back and joins shards into one report.

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace stencilref::validate {

/// The version of report.json's schema; readReportJson refuses any other.
inline constexpr int kReportSchemaVersion = 1;

/// How one row came out.
enum class RowStatus {
    Pass,   ///< as the scene expects
    Skip,   ///< not judged: the engine under test gave no image for the scene (`--missing skip`)
    Fail,   ///< not as the scene expects
    Error,  ///< the row could not be run (bad scene, missing image, timeout, render failure)
};
/// "pass", "skip", "fail" or "error".
const char* rowStatusName(RowStatus status);

/// An inclusive pixel rectangle, row 0 at the top (compare's BoundingBox).
struct PixelBox {
    int x0 = 0, y0 = 0, x1 = 0, y1 = 0;

    bool operator==(const PixelBox&) const = default;
};

/// One artifact class's pixels in a row's comparison.
struct ClassCount {
    std::string name;             ///< compare's class name ("mirror_leak", ...)
    std::size_t pixels = 0;       ///< failing pixels of that class
    bool fails = false;           ///< the class, on its own, fails the verdict (beyond its budget)
    bool expected = false;        ///< the scene's expectation lists it
    std::optional<PixelBox> box;  ///< where its pixels are; nullopt when it has none

    bool operator==(const ClassCount&) const = default;
};

/// The generic metrics of a row's comparison (sRGB, 1/255 units unless stated).
struct RowMetrics {
    double meanError = 0.0;
    double maxError = 0.0;
    int maxX = 0, maxY = 0;  ///< the max's pixel
    double rmse = 0.0;
    std::optional<double> psnr;  ///< nullopt: identical
    double p99 = 0.0;
    std::size_t pixels = 0;
    std::size_t pixelsOverWarn = 0;
    std::size_t pixelsOverFail = 0;

    bool operator==(const RowMetrics&) const = default;
};

/// Smaller copies of a row's four PNGs (relative paths); empty when not made.
struct ImageCopies {
    std::string reference, test, diff, classes;

    bool operator==(const ImageCopies&) const = default;
};

/// The files of a row, relative to the report folder (empty when not made).
struct RowImages {
    std::string reference;  ///< the reference's sRGB PNG
    std::string test;       ///< the test's sRGB PNG
    std::string diff;       ///< the diff map PNG
    std::string classes;    ///< the class map PNG
    std::string referenceExr;
    std::string testExr;
    /// Small copies for the page's list (writeReport makes them; kThumbnailWidth wide).
    ImageCopies thumbnails;
    /// Mid-size copies for the detail view at fit (kPreviewWidth wide, made the same way), so
    /// that a 4K row's view decodes full images only when zoomed in.
    ImageCopies previews;
    int width = 0, height = 0;  ///< the PNGs' size in pixels (0: unknown)
    double diffScale = 0.0;     ///< the diff map's |reference − test| scale (0: no diff map)

    bool operator==(const RowImages&) const = default;
};

/// The width of the row thumbnails in pixels (their height keeps the aspect ratio). Thumbnails
/// are made only of images wider than this.
inline constexpr int kThumbnailWidth = 160;
/// The width of the detail view's previews in pixels; made only of images wider than this.
inline constexpr int kPreviewWidth = 1280;

/// One scene × expectation set × variant.
struct Row {
    std::string scene;      ///< the scene's name (its file's stem)
    std::string sceneFile;  ///< the scene file as validate was given it
    int set = 0;            ///< the expectation set's index (0 when the scene has one)
    std::string reference;  ///< the reference's settings in words ("max depth 1, spp 1")
    std::string variant;    ///< "stencil", "naive", "no-clip-plane", ...; the user's image name
                            ///< with --test
    std::string expected;   ///< "pass" or the expected classes joined by ", "
    RowStatus status = RowStatus::Pass;
    std::string verdict;  ///< compare's verdict ("pass", "warn", "fail"); empty on error
    std::string reason;   ///< compare's reason sentence
    std::string message;  ///< why the row is not as expected, or the error; empty on pass
    std::vector<ClassCount> classes;  ///< every class with pixels or expected, in class order
    RowMetrics metrics;
    RowImages images;
    std::vector<std::string> commands;  ///< shell commands that reproduce the row
    double seconds = 0.0;               ///< wall time of the row's renders and comparison

    bool operator==(const Row&) const = default;
};

/// The reference check against the goldens in the repository (`--check-goldens`).
struct GoldenCheck {
    std::string scene;
    int set = 0;
    bool exact = false;  ///< every channel compared exactly (same CPU ISA and Embree version)
    std::string why;     ///< why the check was tolerant, when it was
    RowStatus status = RowStatus::Pass;
    std::string message;   ///< what differed, or the error
    double seconds = 0.0;  ///< wall time of the check (reading the golden and comparing)

    bool operator==(const GoldenCheck&) const = default;
};

/// The settings that must agree between shards of one report.
struct ReportSettings {
    std::string toolVersion;  ///< stencilref's version
    int spp = 1;
    bool testMode = false;            ///< --test: the user's images instead of the rasterizer's
    std::string shard;                ///< "i/n", or empty when not sharded
    std::vector<std::string> scenes;  ///< every scene file of the whole suite (all shards), sorted

    bool operator==(const ReportSettings&) const = default;
};

/// The machine and libraries a report was made with.
struct Environment {
    std::string cpu;  ///< CPU model
    std::string isa;  ///< the instruction set the ray tracer used
    std::string embreeVersion;
    std::string mesaVersion;
    std::string llvmVersion;
    std::string glRenderer;
    std::string openImageIOVersion;
    std::string hostname;  ///< the machine's host name (empty: unknown)

    bool operator==(const Environment&) const = default;
};

/// A whole validation run (or a merge of shards).
struct Report {
    int schemaVersion = kReportSchemaVersion;
    ReportSettings settings;
    Environment environment;
    std::vector<Row> rows;  ///< sorted by scene file, set, then variant
    std::vector<GoldenCheck> goldens;
    bool goldensUpdated = false;  ///< --update-goldens rewrote them
    /// When the run started, UTC, as "YYYY-MM-DDTHH:MM:SS" (empty: unknown). Taken once, by
    /// validate; the writers only copy it, so the same report gives the same bytes.
    std::string startedAt;
    double totalSeconds = 0.0;
    double cpuSeconds = 0.0;  ///< user + system time of the process
    std::string slowestScene;
    double slowestSeconds = 0.0;

    /// Pass when every row and golden check passed or was skipped; Error when any errored; else
    /// Fail.
    RowStatus status() const;
    /// The exit code: 0 pass, 1 fail, 2 any error.
    int exitCode() const;

    bool operator==(const Report&) const = default;
};

/// Writes index.html, report.json, junit.xml and summary.md into `dir` (which exists); each file
/// whole or not at all. The row images are already there: first, every row PNG that is there
/// gets a thumbnail beside it (addThumbnails), and the files name them.
void writeReport(const Report& report, const std::filesystem::path& dir);

/// Writes a thumbnail beside each of the rows' PNGs that exists under `dir` (`X.png` gets
/// `X.thumb.png`, kThumbnailWidth wide, and `X.preview.png`, kPreviewWidth wide, when wider)
/// and records them, and the images' size read from the files,
/// in the rows. The
/// reference and test are averaged; the diff and class maps keep each block's brightest pixel,
/// so that a few failing pixels still show. A PNG that cannot be read gets no thumbnail.
void addThumbnails(Report& report, const std::filesystem::path& dir);

/// report.json's text (also what writeReport writes).
std::string reportJson(const Report& report);
/// index.html's text: the page, which shows the row images by their relative paths.
std::string reportHtml(const Report& report);
/// junit.xml's text: one testsuite, one testcase per row and per golden check.
std::string reportJunit(const Report& report);
/// summary.md's text: the Markdown table for a CI job summary.
std::string reportSummary(const Report& report);
/// Reads a report.json. Throws stencilref::Error naming the file and JSON pointer for a file that
/// is not one, or of another schema version.
Report readReportJson(const std::filesystem::path& path);

/// Joins shard reports into one. Throws stencilref::Error when they differ in tool version or
/// settings, when a scene appears in two shards, or when a scene of the suite is in none.
Report mergeReports(const std::vector<Report>& shards);

}  // namespace stencilref::validate
