// `stencilref compare REF TEST`: whether two images agree and, when REF carries the reference
// AOVs, why they do not (compare/compare.h, docs/compare.md). The exit code is the verdict.

#include <cmath>
#include <cstdio>
#include <future>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/json.h"
#include "cli/outputs.h"
#include "compare/compare.h"
#include "core/error.h"
#include "core/image.h"
#include "scenes/limits.h"

namespace stencilref::compare {

// The JSON form of the result (schema "stencilref-compare", version kJsonVersion), documented in
// docs/compare.md. Keys are camelCase; a value that does not exist (a PSNR of identical images,
// an empty class's box) is null, and so is an infinite one (JSON has no infinity).

NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(BoundingBox, x0, y0, x1, y1)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(MaxError, value, x, y, channel, reference, test)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(NonfiniteCount, channel, reference, test)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(ChannelResult, name, tolerance, meanError, maxError,
                                   pixelsOverTolerance)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(LayerReport, receiverPixels, referenceMultiple, testMultiple,
                                   disagree, disagreeBox)
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE(PerceptualResult, pixelsFailed, nonfinitePixels, maxError, x, y)

void to_json(nlohmann::json& j, const Metrics& m) {
    j = {{"pixels", m.pixels},
         {"finitePixels", m.finitePixels},
         {"meanError", m.meanError},
         {"rmse", m.rmse},
         {"psnr", m.psnr},
         {"psnrPeak", m.psnrPeak},
         {"maxError", m.maxError},
         {"percentiles", {{"p50", m.p50}, {"p95", m.p95}, {"p99", m.p99}}},
         {"pixelsOverWarn", m.pixelsOverWarn},
         {"pixelsOverFail", m.pixelsOverFail},
         {"nonfinitePixels", m.nonfinitePixels},
         {"nonfinite", m.nonfinite}};
}

void to_json(nlohmann::json& j, const ClassResult& c) {
    j = {{"name", className(c.cls)}, {"pixels", c.pixels}, {"boundingBox", c.box}};
}

void to_json(nlohmann::json& j, const NotDiagnosable& n) {
    j = {{"class", className(n.cls)}, {"reason", n.reason}};
}

void to_json(nlohmann::json& j, const DoubleBlendReport& d) {
    nlohmann::json histogram = nlohmann::json::object();
    for (const auto& [k, pixels] : d.histogram) histogram[std::to_string(k)] = pixels;
    j = {{"alpha", d.alpha},
         {"kEstimated", d.kEstimated},
         {"note", d.note.empty() ? nlohmann::json(nullptr) : nlohmann::json(d.note)},
         {"histogram", histogram},
         {"fromLuminance", d.fromLuminance},
         {"fromShadowLayers", d.fromShadowLayers}};
}

void to_json(nlohmann::json& j, const Diagnosis& d) {
    j = {{"classes", d.classes},         {"notDiagnosable", d.notDiagnosable},
         {"impossible", d.impossible},   {"undiagnosedPixels", d.undiagnosedPixels},
         {"doubleBlend", d.doubleBlend}, {"layers", d.layers}};
}

}  // namespace stencilref::compare

namespace stencilref::cli {

namespace {

/// The version of the JSON schema; raised whenever a key changes meaning or goes away.
constexpr int kJsonVersion = 1;

/// Registers the flags of `compare` on `sub`, writing into `o`.
void registerCompareOptions(CLI::App& sub, CompareOptions& o) {
    sub.add_option("reference", o.reference,
                   "Reference image: EXR (with the AOVs of docs/aov.md for the diagnosis) or PNG")
        ->required();
    sub.add_option("test", o.test, "Test image: EXR, or PNG (sRGB 8-bit, decoded to linear)")
        ->required();
    sub.add_option("--json", o.json,
                   "Write the result as JSON (schema in docs/compare.md) to FILE; '-' = stdout, "
                   "then nothing else is printed (default: none)")
        ->type_name("FILE|-");
    sub.add_option("--diff-map", o.diffMap,
                   "Write |ref - test| x K as a heat map PNG (black, red, yellow, white; magenta "
                   "= NaN/Inf) (default: none)")
        ->type_name("FILE.png")
        ->check(extensionIn({".png"}, "PNG"));
    sub.add_option("--diff-scale", o.diffScale, "K, the diff map's gain")
        ->capture_default_str()
        ->check(numberIn(0.0, std::numeric_limits<double>::infinity(), true));
    sub.add_option("--class-map", o.classMap,
                   "Write each failing pixel in its class's colour as a PNG; the legend is in "
                   "docs/compare.md and the JSON (default: none)")
        ->type_name("FILE.png")
        ->check(extensionIn({".png"}, "PNG"));
    sub.add_option("--fail", o.fail,
                   "A pixel fails when a colour channel differs by more than T/255 (in --space)")
        ->type_name("T")
        ->capture_default_str()
        ->check(numberIn(0.0, std::numeric_limits<double>::infinity()));
    sub.add_option("--warn", o.warn,
                   "A pixel warns when a colour channel differs by more than T/255, whether or "
                   "not anything fails")
        ->type_name("T")
        ->capture_default_str()
        ->check(numberIn(0.0, std::numeric_limits<double>::infinity()));
    sub.add_option("--fail-percent", o.failPercentText,
                   "Share of the image (%) allowed to fail: without the diagnosis all failing "
                   "pixels (default: 0, as idiff); with it reflection_mismatch, missing_shadow "
                   "and other together (default: " +
                       formatNumber(compare::kDefaultDiagnosedFailPercent) + ")")
        ->type_name("P")
        ->check(numberIn(0.0, compare::kMaxPercent));
    sub.add_option("--edge-radius", o.edgeRadius,
                   "A failing pixel this close (px) to a reference discontinuity is 'edge' when "
                   "the two-way search matches it")
        ->type_name("PX")
        ->capture_default_str()
        ->check(integerIn(0, compare::kMaxEdgeRadius));
    sub.add_option("--edge-budget", o.edgeBudget, "Share of the image (%) 'edge' pixels may cover")
        ->type_name("P")
        ->capture_default_str()
        ->check(numberIn(0.0, compare::kMaxPercent));
    sub.add_option("--subpixel-bits", o.subpixelBitsText,
                   fmt::format("The coarsest sub-pixel precision the test's rasterizer may have: "
                               "positions up to 2^-(N+1) px off are 'edge' within a surface's "
                               "sub-pixel detail (default: the test's declared "
                               "stencilref:subpixelBits, else {}, GL's minimum)",
                               compare::kDefaultSubpixelBits))
        ->type_name("N")
        ->check(integerIn(0, compare::kMaxSubpixelBits));
    sub.add_option("--channels", o.channels,
                   "Also compare these channels: A (like colour) and AOVs, raw, NAME or "
                   "NAME:TOLERANCE, comma-separated, e.g. objectId,Z:0.001 (default: R,G,B only)")
        ->type_name("LIST");
    sub.add_option("--space", o.space,
                   "srgb: compare R, G, B as a viewer sees them; linear: the stored values")
        ->capture_default_str()
        ->check(CLI::IsMember({"srgb", "linear"}));
    sub.add_flag("--perceptual", o.perceptual,
                 "Add Yee's perceptual metric (OpenImageIO), advisory, never in the verdict "
                 "(default: off)");
    sub.add_flag("--warn-as-error", o.warnAsError,
                 "A warning fails the comparison (exit 1) (default: off)");
    sub.add_flag("--force", o.force,
                 "Compare images of different scenes or shadow alphas (different sampling is "
                 "never compared) (default: off)");
    addThreadsOption(sub, o.threads, "Worker threads");
    sub.add_flag("-q,--quiet", o.quiet, "Print only the verdict line (default: off)");
}

/// `A` and AOV names with optional tolerances from --channels.
void parseChannels(const std::string& list, compare::CompareConfig& config) {
    if (list.empty()) return;
    std::size_t start = 0;
    for (;;) {
        const std::size_t end = list.find(',', start);
        const std::string item = list.substr(start, end - start);
        const std::size_t colon = item.find(':');
        const std::string name = item.substr(0, colon);
        if (name.empty())
            throw Error({}, fmt::format("--channels: empty channel name in '{}'", list));
        compare::ChannelTolerance channel{name, 0.0};
        if (colon != std::string::npos) {
            const std::string text = item.substr(colon + 1);
            char* stop = nullptr;
            channel.tolerance = std::strtod(text.c_str(), &stop);
            if (text.empty() || stop != text.c_str() + text.size() || !(channel.tolerance >= 0.0) ||
                !std::isfinite(channel.tolerance))
                throw Error({}, fmt::format("--channels: tolerance '{}' of {} is not a "
                                            "non-negative number",
                                            text, name));
        }
        if (name == "A")
            config.compareAlpha = true;
        else if (name != "R" && name != "G" && name != "B")
            config.channels.push_back(channel);
        if (end == std::string::npos) break;
        start = end + 1;
    }
}

std::string percent(std::size_t part, std::size_t whole) {
    return fmt::format("{:.3g} %", whole ? 100.0 * double(part) / double(whole) : 0.0);
}

std::string boxText(const std::optional<compare::BoundingBox>& box) {
    if (!box) return "";
    return fmt::format(" in ({}, {})–({}, {})", box->x0, box->y0, box->x1, box->y1);
}

/// The lines an idiff user reads at a glance, then the diagnosis, notes and hints.
std::vector<std::string> reportLines(const CompareOptions& o, const compare::CompareConfig& config,
                                     const compare::CompareResult& r) {
    using namespace compare;
    const Metrics& m = r.metrics;
    const bool srgb = r.space == Space::Srgb;
    std::vector<std::string> lines;
    lines.push_back(fmt::format("compare: {} vs {}: {}×{}, {} in {}", o.reference, o.test, r.width,
                                r.height, fmt::join(r.colourChannels, ""),
                                srgb ? "sRGB" : "linear"));
    const MaxError& e = m.maxError;
    lines.push_back(fmt::format(
        "  mean error {:.6g}, max {:.6g} ({:.3g}/255) at ({}, {}) {}: "
        "reference {:.6g}, test {:.6g}",
        m.meanError, e.value, 255.0 * e.value, e.x, e.y, e.channel, e.reference, e.test));
    lines.push_back(
        fmt::format("  RMSE {:.6g}, PSNR {} (peak {:g}), p50 {:.3g}/255, p95 "
                    "{:.3g}/255, p99 {:.3g}/255",
                    m.rmse, m.psnr ? fmt::format("{:.2f} dB", *m.psnr) : "inf", m.psnrPeak,
                    255.0 * m.p50, 255.0 * m.p95, 255.0 * m.p99));
    lines.push_back(fmt::format(
        "  {} over warn {}/255 ({}), {} over fail {}/255 ({})", pixelCount(m.pixelsOverWarn),
        formatNumber(config.warnThreshold), percent(m.pixelsOverWarn, m.pixels), m.pixelsOverFail,
        formatNumber(config.failThreshold), percent(m.pixelsOverFail, m.pixels)));
    for (const NonfiniteCount& n : m.nonfinite)
        lines.push_back(fmt::format("  NaN/Inf in {}: {} in the reference, {} in the test",
                                    n.channel, n.reference, n.test));
    for (const ChannelResult& c : r.channels)
        lines.push_back(fmt::format(
            "  channel {} (tolerance {}): {} over, max {:g} at "
            "({}, {}): reference {:g}, test {:g}",
            c.name, formatNumber(c.tolerance), pixelCount(c.pixelsOverTolerance), c.maxError.value,
            c.maxError.x, c.maxError.y, c.maxError.reference, c.maxError.test));
    const Diagnosis& d = r.diagnosis;
    if (d.ran) {
        std::vector<std::string> classes;
        for (const ClassResult& c : d.classes)
            if (c.pixels)
                classes.push_back(
                    fmt::format("{} {}{}", className(c.cls), c.pixels, boxText(c.box)));
        lines.push_back(
            fmt::format("  classes: {}",
                        classes.empty() ? "none" : fmt::format("{}", fmt::join(classes, ", "))));
        for (const NotDiagnosable& n : d.notDiagnosable)
            lines.push_back(fmt::format("  not diagnosable: {}: {}", className(n.cls), n.reason));
        if (d.undiagnosedPixels)
            lines.push_back(
                fmt::format("  {} failing pixels could not be diagnosed (other, no "
                            "budget)",
                            d.undiagnosedPixels));
        if (!d.doubleBlend.histogram.empty()) {
            std::vector<std::string> bins;
            for (const auto& [k, n] : d.doubleBlend.histogram)
                bins.push_back(fmt::format("k={}: {}", k, n));
            lines.push_back(
                fmt::format("  double_blend blend counts: {} ({} from luminance, {} "
                            "from shadowLayers)",
                            fmt::join(bins, ", "), d.doubleBlend.fromLuminance,
                            d.doubleBlend.fromShadowLayers));
        }
        if (!d.doubleBlend.note.empty())
            lines.push_back(fmt::format("  double_blend: {}", d.doubleBlend.note));
        if (d.layers)
            lines.push_back(fmt::format(
                "  shadow layers on {} receiver pixels: >= 2 in {} (reference), {} (test); they "
                "disagree on {}{}",
                d.layers->receiverPixels, d.layers->referenceMultiple, d.layers->testMultiple,
                d.layers->disagree, boxText(d.layers->disagreeBox)));
    } else {
        lines.push_back("  no diagnosis: the reference carries no AOVs (idiff's verdict)");
    }
    if (r.perceptual) {
        const compare::PerceptualResult& p = *r.perceptual;
        if (p.nonfinitePixels == r.metrics.pixels)
            lines.push_back(
                fmt::format("  perceptual (Yee, advisory): not comparable, all {} are NaN or Inf",
                            pixelCount(p.nonfinitePixels)));
        else
            lines.push_back(fmt::format(
                "  perceptual (Yee, advisory): {} {}{}, worst at ({}, {})",
                pixelCount(p.pixelsFailed), p.pixelsFailed == 1 ? "differs" : "differ",
                p.nonfinitePixels == 0
                    ? std::string()
                    : fmt::format(" ({} not comparable: NaN or Inf)", p.nonfinitePixels),
                p.x, p.y));
    }
    for (const std::string& note : r.notes) lines.push_back("  note: " + note);
    for (const std::string& hint : r.hints) lines.push_back("  hint: " + hint);
    return lines;
}

std::string verdictLine(const compare::CompareResult& r) {
    std::string status = compare::statusName(r.status);
    for (char& c : status) c = char(std::toupper(static_cast<unsigned char>(c)));
    return fmt::format("{}: {}", status, r.reason);
}

nlohmann::json imageJson(const std::string& file, const compare::ImageInfo& image, bool known) {
    return {{"file", file},
            {"width", image.width},
            {"height", image.height},
            {"channels", image.channels},
            {"provenanceKnown", known},
            {"metadata", image.metadata}};
}

nlohmann::json resultJson(const CompareOptions& o, const compare::CompareConfig& config,
                          const compare::CompareResult& r, const compare::ImageInfo& reference,
                          const compare::ImageInfo& test) {
    using namespace compare;
    nlohmann::json aovs = nlohmann::json::array();
    for (const ChannelTolerance& c : config.channels)
        aovs.push_back({{"name", c.name}, {"tolerance", c.tolerance}});
    nlohmann::json legend = nlohmann::json::array();
    for (int c = 1; c <= kClassCount; ++c) {
        const auto colour = classColour(ArtifactClass(c));
        legend.push_back({{"class", className(ArtifactClass(c))},
                          {"colour", {colour[0], colour[1], colour[2]}}});
    }
    const double failPercent = compare::effectiveFailPercent(config, r.diagnosis.ran);
    return {
        {"schema", "stencilref-compare"},
        {"version", kJsonVersion},
        {"reference", imageJson(o.reference, reference, r.provenance.referenceKnown)},
        {"test", imageJson(o.test, test, r.provenance.testKnown)},
        {"settings",
         {{"space", r.space == Space::Srgb ? "srgb" : "linear"},
          {"colourChannels", r.colourChannels},
          {"aovChannels", aovs},
          {"failThreshold", config.failThreshold},
          {"warnThreshold", config.warnThreshold},
          {"failPercent", failPercent},
          {"edgeRadius", config.edgeRadius},
          {"edgeBudget", config.edgeBudget},
          {"subpixelBits", r.subpixelBits},
          {"force", config.force},
          {"warnAsError", config.warnAsError}}},
        {"metrics", r.metrics},
        {"channels", r.channels},
        {"diagnosis", r.diagnosis.ran ? nlohmann::json(r.diagnosis) : nlohmann::json(nullptr)},
        {"legend", legend},
        {"notes", r.notes},
        {"hints", r.hints},
        {"perceptual", r.perceptual},
        {"maps",
         {{"diff", o.diffMap.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.diffMap)},
          {"diffScale", o.diffScale},
          {"class", o.classMap.empty() ? nlohmann::json(nullptr) : nlohmann::json(o.classMap)}}},
        {"verdict",
         {{"status", statusName(r.status)}, {"reason", r.reason}, {"exitCode", r.exitCode()}}},
    };
}

}  // namespace

int runCompare(const CompareOptions& o) {
    compare::CompareConfig config;
    config.space = o.space == "linear" ? compare::Space::Linear : compare::Space::Srgb;
    config.failThreshold = o.fail;
    config.warnThreshold = o.warn;
    if (!o.failPercentText.empty()) config.failPercent = std::stod(o.failPercentText);
    config.edgeRadius = o.edgeRadius;
    config.edgeBudget = o.edgeBudget;
    if (!o.subpixelBitsText.empty()) config.subpixelBits = std::stoi(o.subpixelBitsText);
    parseChannels(o.channels, config);
    config.force = o.force;
    config.warnAsError = o.warnAsError;
    config.perceptual = o.perceptual;
    config.keepClassMap = !o.classMap.empty();
    config.referenceName = o.reference;
    config.testName = o.test;
    config.threads = o.threads;

    RunOutputs outputs;
    outputs.protect(o.reference);
    outputs.protect(o.test);
    outputs.addText(o.json);
    outputs.addImage(o.diffMap);
    outputs.addImage(o.classMap);

    compare::FileReadOptions read;
    read.maxSide = scenes::kMaxImageSide;
    read.keepImages = !o.diffMap.empty() || !o.classMap.empty();
    compare::FileComparison files;
    try {
        files = compare::compareFiles(o.reference, o.test, config, read);
    } catch (const compare::ForceableError& e) {
        throw Error(e.file(), e.location(), e.message() + " (--force)");
    }
    const compare::CompareResult& result = files.result;
    if (read.keepImages) {
        const Image& reference = *files.referenceImage;
        const Image& test = *files.testImage;
        // libpng compresses on one thread: the diff map's PNG is written on another while the
        // class map is made and written.
        std::future<void> diffWritten;
        if (!o.diffMap.empty())
            diffWritten = std::async(
                std::launch::async,
                [&outputs, &o](const DisplayImage& map) { outputs.stageImage(map, o.diffMap); },
                compare::makeDiffMap(reference, test, config, o.diffScale));
        if (!o.classMap.empty())
            outputs.stageImage(compare::makeClassMap(reference, result), o.classMap);
        if (diffWritten.valid()) diffWritten.get();
    }
    if (!o.json.empty())
        outputs.stageText(o.json,
                          jsonText(resultJson(o, config, result, files.reference, files.test)));
    outputs.commit();

    if (o.json != "-") {
        if (!o.quiet)
            for (const std::string& line : reportLines(o, config, result))
                fmt::print("{}\n", escapeControlCharacters(line));  // names from the files
        fmt::print("{}\n", escapeControlCharacters(verdictLine(result)));
        std::fflush(stdout);
    }
    return result.exitCode();
}

CLI::App* addCompareCommand(CLI::App& app, CompareOptions& options) {
    CLI::App* sub = app.add_subcommand(
        "compare",
        "Compare TEST against REF: idiff's metrics without its false passes, and, when REF\n"
        "carries the reference AOVs (trace --layers --virtual), the class of every failing\n"
        "pixel (docs/compare.md). Exit 0 pass or warn, 1 the comparison failed, 2 trouble.");
    registerCompareOptions(*sub, options);
    return sub;
}

}  // namespace stencilref::cli
