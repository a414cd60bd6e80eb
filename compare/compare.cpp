// compare(): checks the inputs, runs the metrics pass, the diagnosis when the reference carries
// the AOVs, the advisory extras, and decides the verdict from the classes and their budgets.

#include "compare/compare.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "compare/detail/compare.h"
#include "compare/detail/diagnosis.h"
#include "compare/detail/metadata.h"
#include "compare/detail/metrics.h"
#include "compare/detail/perceptual.h"
#include "compare/detail/pixels.h"
#include "core/aov.h"
#include "core/error.h"
#include "core/threads.h"

namespace stencilref::compare {

namespace {

struct ClassInfo {
    ArtifactClass cls;
    const char* name;
    std::array<std::uint8_t, 3> colour;
};

constexpr std::array<ClassInfo, kClassCount + 1> kClasses = {{
    {ArtifactClass::None, "none", {0, 0, 0}},
    {ArtifactClass::Nonfinite, "nonfinite", {255, 0, 255}},
    {ArtifactClass::Edge, "edge", {255, 255, 0}},
    {ArtifactClass::MirrorLeak, "mirror_leak", {0, 255, 255}},
    {ArtifactClass::ReflectionMismatch, "reflection_mismatch", {0, 110, 255}},
    {ArtifactClass::DoubleBlend, "double_blend", {255, 0, 0}},
    {ArtifactClass::ShadowOverhang, "shadow_overhang", {255, 140, 0}},
    {ArtifactClass::FalseShadow, "false_shadow", {150, 60, 255}},
    {ArtifactClass::MissingShadow, "missing_shadow", {0, 220, 0}},
    {ArtifactClass::Other, "other", {255, 255, 255}},
}};

static_assert([] {
    for (std::size_t i = 0; i < kClasses.size(); ++i)
        if (std::size_t(kClasses[i].cls) != i) return false;
    return true;
}());

void checkConfig(const CompareConfig& c) {
    const auto bad = [](const std::string& what) { return Error({}, "compare: " + what); };
    if (!(c.failThreshold >= 0.0) || !std::isfinite(c.failThreshold))
        throw bad(fmt::format("fail threshold {} is not a non-negative number", c.failThreshold));
    if (!(c.warnThreshold >= 0.0) || !std::isfinite(c.warnThreshold))
        throw bad(fmt::format("warn threshold {} is not a non-negative number", c.warnThreshold));
    if (c.failPercent && !(*c.failPercent >= 0.0 && *c.failPercent <= kMaxPercent))
        throw bad(fmt::format("fail percentage {} is not in [0, {}]", *c.failPercent, kMaxPercent));
    if (!(c.edgeBudget >= 0.0 && c.edgeBudget <= kMaxPercent))
        throw bad(fmt::format("edge budget {} is not in [0, {}]", c.edgeBudget, kMaxPercent));
    if (c.edgeRadius < 0 || c.edgeRadius > kMaxEdgeRadius)
        throw bad(fmt::format("edge radius {} is not in [0, {}]", c.edgeRadius, kMaxEdgeRadius));
    if (c.subpixelBits && (*c.subpixelBits < 0 || *c.subpixelBits > kMaxSubpixelBits))
        throw bad(
            fmt::format("sub-pixel bits {} is not in 0..{}", *c.subpixelBits, kMaxSubpixelBits));
    if (c.threads < 0) throw bad(fmt::format("thread count {} is negative", c.threads));
    for (const ChannelTolerance& ch : c.channels) {
        if (ch.name.empty()) throw bad("an empty channel name");
        if (ch.name == "R" || ch.name == "G" || ch.name == "B" || ch.name == "A")
            throw bad(fmt::format("channel '{}' is a colour channel, not an AOV", ch.name));
        if (!(ch.tolerance >= 0.0) || !std::isfinite(ch.tolerance))
            throw bad(fmt::format("channel '{}': tolerance {} is not a non-negative number",
                                  ch.name, ch.tolerance));
    }
}

std::size_t budgetPixels(double percent, std::size_t pixels) {
    return std::size_t(std::floor(percent / 100.0 * double(pixels)));
}

/// A percentage the user gave, exactly (formatNumber): a budget of 0.15 % is not "0.2 %".
std::string percentText(double percent) { return formatNumber(percent) + " %"; }

/// Decides status and reason from the metrics and the classes.
void decideVerdict(CompareResult& r, const CompareConfig& c) {
    const Metrics& m = r.metrics;
    std::vector<std::string> failures;
    const std::string thresholds = formatNumber(c.failThreshold) + "/255";
    if (r.diagnosis.ran) {
        const Diagnosis& d = r.diagnosis;
        const auto count = [&](ArtifactClass cls) { return d.of(cls).pixels; };
        for (int k = 1; k <= kClassCount; ++k)
            if (const auto cls = ArtifactClass(k); detail::hasNoBudget(cls) && count(cls) > 0)
                failures.push_back(fmt::format("{} {}", count(cls), className(cls)));
        const std::size_t edgeBudget = budgetPixels(c.edgeBudget, m.pixels);
        if (count(ArtifactClass::Edge) > edgeBudget)
            failures.push_back(fmt::format("{} edge, over the edge budget of {} ({})",
                                           count(ArtifactClass::Edge), edgeBudget,
                                           percentText(c.edgeBudget)));
        if (d.undiagnosedPixels > 0) {
            std::vector<std::string> names;
            for (const NotDiagnosable& n : d.notDiagnosable) names.emplace_back(className(n.cls));
            names.erase(std::unique(names.begin(), names.end()), names.end());
            failures.push_back(
                fmt::format("{} undiagnosed (other with no budget: {} could not "
                            "be diagnosed)",
                            d.undiagnosedPixels, fmt::join(names, ", ")));
        }
        const double percent = effectiveFailPercent(c, true);
        const std::size_t rest = sharedBudgetPixels(r);
        const std::size_t budget = budgetPixels(percent, m.pixels);
        if (sharedBudgetFails(r, c))
            failures.push_back(fmt::format("{} {}, over {} shared budget of {} ({})", rest,
                                           sharedBudgetWords(r),
                                           sharedBudgetClasses(r).size() == 1 ? "the" : "their",
                                           budget, percentText(percent)));
    } else {
        if (m.nonfinitePixels > 0)
            failures.push_back(fmt::format("{} with NaN or Inf", m.nonfinitePixels));
        const double percent = effectiveFailPercent(c, false);
        const std::size_t budget = budgetPixels(percent, m.pixels);
        if (m.pixelsOverFail > budget)
            failures.push_back(
                percent > 0.0
                    ? fmt::format("{} over the fail threshold {}, over the budget of {} ({})",
                                  m.pixelsOverFail, thresholds, budget, percentText(percent))
                    : fmt::format("{} over the fail threshold {}", m.pixelsOverFail, thresholds));
    }
    if (!failures.empty()) {
        r.status = Status::Fail;
        r.reason = fmt::format("pixels: {}", fmt::join(failures, "; "));
        return;
    }
    if (m.pixelsOverWarn > 0) {
        r.status = c.warnAsError ? Status::Fail : Status::Warn;
        r.reason = fmt::format("{} over the warn threshold {}/255", pixelCount(m.pixelsOverWarn),
                               formatNumber(c.warnThreshold));
        if (m.pixelsOverFail > 0)
            r.reason += fmt::format(", of which {} {} within {} budget", m.pixelsOverFail,
                                    m.pixelsOverFail == 1 ? "fails" : "fail",
                                    m.pixelsOverFail == 1 ? "its" : "their");
        if (c.warnAsError) r.reason += " (warnings fail)";
        return;
    }
    r.status = Status::Pass;
    r.reason =
        fmt::format("no pixel over the warn threshold {}/255", formatNumber(c.warnThreshold));
}

}  // namespace

const char* className(ArtifactClass cls) { return kClasses[std::size_t(cls)].name; }

std::array<std::uint8_t, 3> classColour(ArtifactClass cls) {
    return kClasses[std::size_t(cls)].colour;
}

const char* statusName(Status status) {
    switch (status) {
        case Status::Pass:
            return "pass";
        case Status::Warn:
            return "warn";
        case Status::Fail:
            return "fail";
    }
    return "fail";
}

namespace detail {

bool hasNoBudget(ArtifactClass cls) {
    return cls == ArtifactClass::Nonfinite || cls == ArtifactClass::MirrorLeak ||
           cls == ArtifactClass::DoubleBlend || cls == ArtifactClass::ShadowOverhang ||
           cls == ArtifactClass::FalseShadow;
}

void forEachRow(int height, int threads, const std::function<void(int)>& body) {
    const auto run = [&] {
        tbb::parallel_for(tbb::blocked_range<int>(0, height),
                          [&](const tbb::blocked_range<int>& r) {
                              for (int y = r.begin(); y < r.end(); ++y) body(y);
                          });
    };
    if (threads > 0) {
        tbb::task_arena arena(usableThreads(threads));
        arena.execute(run);
    } else {
        run();
    }
}

AovPlanes aovPlanes(const Image& image) {
    const auto plane = [&](const char* name) -> const float* {
        const auto c = image.findChannel(name);
        return c ? image.channel(*c).data() : nullptr;
    };
    AovPlanes p;
    p.mirror = plane(aov::kMirror);
    p.bounces = plane(aov::kBounces);
    p.objectId = plane(aov::kObjectId);
    p.receiver = plane(aov::kReceiver);
    p.shadow = plane(aov::kShadow);
    p.shadowLayers = plane(aov::kShadowLayers);
    p.z = plane(aov::kZ);
    p.stencil = plane(aov::kStencil);
    return p;
}

std::vector<VirtualImage> virtualImages(const Image& image) {
    std::vector<VirtualImage> out;
    for (const std::string& name : image.channelNames()) {
        const auto parsed = aov::parseVirtualChannel(name);
        if (!parsed || parsed->component != 'R') continue;
        const int id = parsed->mirrorObjectId;
        VirtualImage v;
        v.mirrorId = id;
        v.planes.count = 3;
        for (int c = 0; c < 3; ++c)
            v.planes.lane[c] = image.channel(aov::virtualChannel(id, "RGB"[c])).data();
        out.push_back(v);
    }
    std::sort(out.begin(), out.end(),
              [](const VirtualImage& a, const VirtualImage& b) { return a.mirrorId < b.mirrorId; });
    return out;
}

}  // namespace detail

std::size_t sharedBudgetPixels(const CompareResult& result) {
    const Diagnosis& d = result.diagnosis;
    if (!d.ran) return 0;
    return d.of(ArtifactClass::ReflectionMismatch).pixels +
           d.of(ArtifactClass::MissingShadow).pixels + d.of(ArtifactClass::Other).pixels -
           d.undiagnosedPixels;
}

std::vector<std::pair<ArtifactClass, std::size_t>> sharedBudgetClasses(
    const CompareResult& result) {
    std::vector<std::pair<ArtifactClass, std::size_t>> out;
    const Diagnosis& d = result.diagnosis;
    if (!d.ran) return out;
    for (const ArtifactClass cls :
         {ArtifactClass::ReflectionMismatch, ArtifactClass::MissingShadow, ArtifactClass::Other}) {
        // The undiagnosed pixels are counted as other, and have no budget of their own.
        const std::size_t less = cls == ArtifactClass::Other ? d.undiagnosedPixels : 0;
        if (d.of(cls).pixels > less) out.emplace_back(cls, d.of(cls).pixels - less);
    }
    return out;
}

std::string sharedBudgetWords(const CompareResult& result) {
    const auto classes = sharedBudgetClasses(result);
    if (classes.size() == 1) return std::string(className(classes[0].first));
    std::string out;
    for (std::size_t k = 0; k < classes.size(); ++k) {
        if (k > 0) out += k + 1 == classes.size() ? " and " : ", ";
        out += fmt::format("{} ({})", className(classes[k].first), classes[k].second);
    }
    return out;
}

std::string pixelCount(std::size_t n) { return fmt::format("{} pixel{}", n, n == 1 ? "" : "s"); }

bool sharedBudgetFails(const CompareResult& result, const CompareConfig& config) {
    return sharedBudgetPixels(result) >
           budgetPixels(effectiveFailPercent(config, true), result.metrics.pixels);
}

std::vector<ArtifactClass> failingClasses(const CompareResult& result,
                                          const CompareConfig& config) {
    std::vector<ArtifactClass> failing;
    const Diagnosis& d = result.diagnosis;
    if (!d.ran) return failing;
    const std::size_t pixels = result.metrics.pixels;
    const std::size_t edgeBudget = budgetPixels(config.edgeBudget, pixels);
    const std::size_t budget = budgetPixels(effectiveFailPercent(config, true), pixels);
    for (int k = 1; k <= kClassCount; ++k) {
        const auto cls = ArtifactClass(k);
        std::size_t count = d.of(cls).pixels;
        bool fails = false;
        if (detail::hasNoBudget(cls))
            fails = count > 0;
        else if (cls == ArtifactClass::Edge)
            fails = count > edgeBudget;
        else if (cls == ArtifactClass::Other)
            fails = d.undiagnosedPixels > 0 || count - d.undiagnosedPixels > budget;
        else
            fails = count > budget;
        if (fails) failing.push_back(cls);
    }
    return failing;
}

namespace {

/// The checks both entry points make before any pixel: the config, the sizes, the asked
/// The sub-pixel precision an image declares (aov::kMetaSubpixelBits), nullopt when it
/// declares none; a value that is no whole number in 0..kMaxSubpixelBits is an error.
std::optional<int> declaredSubpixelBits(const ImageInfo& image, const std::string& name) {
    const auto it = image.metadata.find(aov::kMetaSubpixelBits);
    if (it == image.metadata.end()) return std::nullopt;
    const std::string& text = it->second;
    int bits = -1;
    if (!text.empty() && text.size() <= 2 &&
        std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; }))
        bits = std::stoi(text);
    if (bits < 0 || bits > kMaxSubpixelBits)
        throw Error(name, fmt::format("metadata '{}' is '{}': a whole number in 0..{} was expected",
                                      aov::kMetaSubpixelBits, text, kMaxSubpixelBits));
    return bits;
}

/// channels, the metadata. Fills the result's size, space and provenance.
void checkPair(const ImageInfo& reference, const ImageInfo& test, const CompareConfig& config,
               CompareResult& result) {
    checkConfig(config);
    const std::string& refName = config.referenceName;
    const std::string& testName = config.testName;
    if (reference.width <= 0 || reference.height <= 0) throw Error(refName, "the image is empty");
    if (reference.width != test.width || reference.height != test.height)
        throw Error(testName,
                    fmt::format("the image is {}×{} but {} is {}×{}: sizes must match", test.width,
                                test.height, refName, reference.width, reference.height));
    for (const ChannelTolerance& ch : config.channels)
        for (const auto& [image, name] : {std::pair{&reference, &refName}, {&test, &testName}})
            if (std::find(image->channels.begin(), image->channels.end(), ch.name) ==
                image->channels.end())
                throw Error(*name, fmt::format("the image has no channel '{}', which is asked "
                                               "for (it has {})",
                                               ch.name, fmt::join(image->channels, ", ")));
    result.width = reference.width;
    result.height = reference.height;
    result.space = config.space;
    result.provenance = detail::checkProvenance(reference, test, config, result.notes);
    result.subpixelBits = config.subpixelBits
                              ? *config.subpixelBits
                              : declaredSubpixelBits(test, testName).value_or(kDefaultSubpixelBits);
}

detail::MetricsInput metricsInput(const ImageInfo& reference, const CompareConfig& config,
                                  bool keepState) {
    detail::MetricsInput in;
    in.width = reference.width;
    in.height = reference.height;
    in.encoder = detail::Encoder(config.space);
    for (int c = 0; c < (config.compareAlpha ? 4 : 3); ++c)
        in.colourNames.emplace_back(Image::kColourChannels[c]);
    for (const ChannelTolerance& ch : config.channels)
        in.aovs.push_back({ch.name, nullptr, nullptr, ch.tolerance, ch.name == aov::kZ});
    in.failThreshold = config.failThreshold / 255.0;
    in.warnThreshold = config.warnThreshold / 255.0;
    in.keepState = keepState;
    in.threads = config.threads;
    return in;
}

/// The asked AOV channels of two images (or bands), planes filled in.
std::vector<detail::ComparedAov> comparedAovs(const Image& reference, const Image& test,
                                              const CompareConfig& config) {
    std::vector<detail::ComparedAov> aovs;
    for (const ChannelTolerance& ch : config.channels)
        aovs.push_back({ch.name, reference.channel(ch.name).data(), test.channel(ch.name).data(),
                        ch.tolerance, ch.name == aov::kZ});
    return aovs;
}

/// Rows the metrics pass takes between two looks at the deadline: a band of a 3840-wide image
/// takes a few milliseconds.
constexpr int kDeadlineRows = 64;

/// `planes` moved on by `pixels` (to the first pixel of a band).
detail::ColourPlanes advanced(detail::ColourPlanes planes, std::size_t pixels) {
    for (const float*& lane : planes.lane)
        if (lane) lane += pixels;
    return planes;
}

std::vector<detail::ComparedAov> advanced(std::vector<detail::ComparedAov> aovs,
                                          std::size_t pixels) {
    for (detail::ComparedAov& a : aovs) {
        a.reference += pixels;
        a.test += pixels;
    }
    return aovs;
}

/// Without the diagnosis: the class map's failing pixels are `other` (or `nonfinite`).
std::vector<ArtifactClass> genericClassMap(const std::uint8_t* state, std::size_t pixels) {
    std::vector<ArtifactClass> classMap(pixels);
    for (std::size_t i = 0; i < pixels; ++i)
        classMap[i] = state[i] & detail::kNonfinite ? ArtifactClass::Nonfinite
                      : state[i] & detail::kFails   ? ArtifactClass::Other
                                                    : ArtifactClass::None;
    return classMap;
}

}  // namespace

bool wantsHints(const Metrics& m) { return m.pixelsOverFail > 0; }

void setHints(CompareResult& r, std::vector<std::string> hints) {
    r.hints = std::move(hints);
    // A set-up mistake that explains most of the difference comes first: the artifact classes
    // of a wrongly set-up image mislead.
    if (r.status == Status::Fail && !r.hints.empty())
        r.reason = fmt::format("set-up mismatch: {}; secondary, the classes: {}", r.hints.front(),
                               r.reason);
}

ImageInfo headerOf(const Image& image) {
    return {image.width(), image.height(), image.channelNames(), image.metadata()};
}

bool canDiagnose(const std::vector<std::string>& referenceChannels) {
    return detail::missingDiagnosisAovs(referenceChannels).empty();
}

CompareResult compare(const Image& reference, const Image& test, const CompareConfig& config) {
    const ImageInfo refHeader = headerOf(reference);
    CompareResult result;
    checkPair(refHeader, headerOf(test), config, result);

    const std::vector<std::string> missing = detail::missingDiagnosisAovs(refHeader.channels);
    detail::MetricsPass pass(
        metricsInput(refHeader, config, missing.empty() || config.keepClassMap));
    const detail::ColourPlanes refColour = detail::colourPlanes(reference, config.compareAlpha);
    const detail::ColourPlanes testColour = detail::colourPlanes(test, config.compareAlpha);
    const std::vector<detail::ComparedAov> aovs = comparedAovs(reference, test, config);
    const std::size_t width = std::size_t(reference.width());
    for (int y = 0; y < reference.height(); y += kDeadlineRows) {
        config.deadline.check(config.testName);
        const std::size_t at = std::size_t(y) * width;
        pass.addRows(advanced(refColour, at), advanced(testColour, at), advanced(aovs, at), y,
                     std::min(kDeadlineRows, reference.height() - y));
    }
    pass.finish();
    config.deadline.check(config.testName);
    result.colourChannels =
        std::vector<std::string>(Image::kColourChannels, Image::kColourChannels + refColour.count);
    result.metrics = pass.metrics;
    result.channels = pass.channels;

    std::vector<ArtifactClass> classMap;
    if (missing.empty()) {
        detail::DiagnosisInput d;
        d.reference = &reference;
        d.test = &test;
        d.config = &config;
        d.referenceColour = refColour;
        d.testColour = testColour;
        d.aovs = aovs;
        d.state = pass.state.get();
        d.shadowAlpha = result.provenance.shadowAlpha;
        d.subpixelBits = result.subpixelBits;
        const auto alpha = reference.metadata().find(aov::kMetaShadowAlpha);
        d.shadowless = alpha != reference.metadata().end() && alpha->second == aov::kNoShadow;
        result.diagnosis = detail::diagnose(d, classMap);
        config.deadline.check(config.testName);
        for (const NotDiagnosable& n : result.diagnosis.impossible)
            result.notes.push_back(fmt::format("{} cannot occur: {}", className(n.cls), n.reason));
    } else {
        if (missing.size() < detail::kDiagnosisAovs.size())
            result.notes.push_back(fmt::format("{} has only some of the AOVs (no {}): no diagnosis",
                                               config.referenceName, fmt::join(missing, ", ")));
        if (config.keepClassMap)
            classMap = genericClassMap(pass.state.get(), reference.pixelCount());
    }
    pass.state.reset();
    if (config.keepClassMap) result.classMap = std::move(classMap);
    std::vector<ArtifactClass>().swap(classMap);

    if (config.perceptual)
        result.perceptual = detail::measurePerceptual(reference, test, config.threads);
    config.deadline.check(config.testName);
    std::vector<std::string> hints;
    if (wantsHints(result.metrics)) hints = findHints(reference, test, config);
    config.deadline.check(config.testName);

    detail::fillPercentiles(result.metrics, pass, config.threads);
    decideVerdict(result, config);
    setHints(result, std::move(hints));
    return result;
}

struct BandComparison::Impl {
    CompareConfig config;
    CompareResult result;
    detail::MetricsPass pass;
    int nextRow = 0;

    /// The pair checked before anything is allocated for it.
    static CompareResult checked(const ImageInfo& reference, const ImageInfo& test,
                                 const CompareConfig& c) {
        CompareResult r;
        checkPair(reference, test, c, r);
        return r;
    }

    Impl(const ImageInfo& reference, const ImageInfo& test, const CompareConfig& c)
        : config(c),
          result(checked(reference, test, c)),
          pass(metricsInput(reference, c, c.keepClassMap)) {
        const std::vector<std::string> missing = detail::missingDiagnosisAovs(reference.channels);
        if (missing.size() < detail::kDiagnosisAovs.size())
            result.notes.push_back(
                fmt::format("{} has {} of the AOVs: compared in bands, without the diagnosis",
                            c.referenceName, missing.empty() ? "all" : "only some"));
    }
};

BandComparison::BandComparison(const ImageInfo& reference, const ImageInfo& test,
                               const CompareConfig& config)
    : m_impl(std::make_unique<Impl>(reference, test, config)) {}

BandComparison::~BandComparison() = default;

void BandComparison::addRows(const Image& reference, const Image& test, int y, int rows) {
    Impl& m = *m_impl;
    STENCILREF_CHECK_EQ(y, m.nextRow);
    STENCILREF_CHECK(rows >= 0 && rows <= reference.height() && rows <= test.height());
    m.config.deadline.check(m.config.testName);
    m.pass.addRows(detail::colourPlanes(reference, m.config.compareAlpha),
                   detail::colourPlanes(test, m.config.compareAlpha),
                   comparedAovs(reference, test, m.config), y, rows);
    m.nextRow += rows;
}

CompareResult BandComparison::finish() {
    Impl& m = *m_impl;
    STENCILREF_CHECK_EQ(m.nextRow, m.result.height);
    m.pass.finish();
    CompareResult& result = m.result;
    result.colourChannels = std::vector<std::string>(
        Image::kColourChannels, Image::kColourChannels + (m.config.compareAlpha ? 4 : 3));
    result.metrics = m.pass.metrics;
    result.channels = m.pass.channels;
    if (m.config.keepClassMap)
        result.classMap = genericClassMap(m.pass.state.get(),
                                          std::size_t(result.width) * std::size_t(result.height));
    m.pass.state.reset();
    detail::fillPercentiles(result.metrics, m.pass, m.config.threads);
    decideVerdict(result, m.config);
    return std::move(result);
}

}  // namespace stencilref::compare
