// The pair's provenance: each image's stencilref metadata is read and checked for
// self-contradiction, then the two are held against each other. Different sampling is always
// refused (the images are not comparable pixel by pixel); a different scene or shadow alpha is
// refused unless forced; a different mirror depth is compared and reported.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "compare/detail/pixels.h"
#include "core/aov.h"
#include "core/error.h"

namespace stencilref::compare::detail {

namespace {

/// One image's metadata, parsed.
struct Provenance {
    bool known = false;  ///< it has at least one stencilref key
    std::optional<int> spp;
    std::vector<std::pair<float, float>> offsets;
    std::optional<int> maxDepth;
    std::optional<std::string> sceneHash;
    bool alphaGiven = false;     ///< shadowAlpha is present
    std::optional<float> alpha;  ///< its value; nullopt with alphaGiven for "none"
};

bool hasChannel(const ImageHeader& image, const std::string& name) {
    return std::find(image.channels.begin(), image.channels.end(), name) != image.channels.end();
}

std::optional<long> parseInteger(const std::string& text) {
    long value = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
    return value;
}

std::optional<float> parseFloat(const std::string& text) {
    if (text.empty()) return std::nullopt;
    char* end = nullptr;
    const float value = std::strtof(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(value)) return std::nullopt;
    return value;
}

std::vector<std::string> split(const std::string& text, char separator) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    for (;;) {
        const std::size_t end = text.find(separator, start);
        parts.push_back(text.substr(start, end - start));
        if (end == std::string::npos) return parts;
        start = end + 1;
    }
}

Provenance readProvenance(const ImageHeader& image, const std::string& name) {
    Provenance p;
    const auto& m = image.metadata;
    for (const char* key : aov::kMetadataKeys)
        if (m.contains(key)) p.known = true;
    if (!p.known) return p;
    const auto contradiction = [&](const std::string& message) {
        return Error(name, "metadata contradicts itself: " + message);
    };
    const auto value = [&](const char* key) -> std::optional<std::string> {
        const auto it = m.find(key);
        if (it == m.end()) return std::nullopt;
        return it->second;
    };

    const auto spp = value(aov::kMetaSpp);
    const auto offsets = value(aov::kMetaOffsets);
    if (spp.has_value() != offsets.has_value())
        throw contradiction(fmt::format("'{}' is given without '{}'",
                                        spp ? aov::kMetaSpp : aov::kMetaOffsets,
                                        spp ? aov::kMetaOffsets : aov::kMetaSpp));
    if (spp) {
        const auto n = parseInteger(*spp);
        if (!n || *n < 1 || *n > 1 << 20)
            throw contradiction(
                fmt::format("{} is '{}', not a positive integer", aov::kMetaSpp, *spp));
        p.spp = int(*n);
        for (const std::string& pair : split(*offsets, ';')) {
            const std::vector<std::string> xy = split(pair, ',');
            const auto x = xy.size() == 2 ? parseFloat(xy[0]) : std::nullopt;
            const auto y = xy.size() == 2 ? parseFloat(xy[1]) : std::nullopt;
            if (!x || !y || *x < 0.0f || *x >= 1.0f || *y < 0.0f || *y >= 1.0f)
                throw contradiction(fmt::format("{} holds '{}', not an offset x,y in [0,1)²",
                                                aov::kMetaOffsets, pair));
            p.offsets.emplace_back(*x, *y);
        }
        if (p.offsets.size() != std::size_t(*p.spp))
            throw contradiction(fmt::format("{} is {} but {} lists {} offsets", aov::kMetaSpp,
                                            *p.spp, aov::kMetaOffsets, p.offsets.size()));
    }
    if (const auto depth = value(aov::kMetaMaxDepth)) {
        const auto n = parseInteger(*depth);
        if (!n || *n < 0 || *n > 1 << 20)
            throw contradiction(
                fmt::format("{} is '{}', not a non-negative integer", aov::kMetaMaxDepth, *depth));
        p.maxDepth = int(*n);
    }
    if (const auto hash = value(aov::kMetaSceneHash)) p.sceneHash = *hash;
    if (const auto alpha = value(aov::kMetaShadowAlpha)) {
        p.alphaGiven = true;
        if (*alpha != aov::kNoShadow) {
            p.alpha = parseFloat(*alpha);
            if (!p.alpha)
                throw contradiction(fmt::format("{} is '{}', neither a number nor '{}'",
                                                aov::kMetaShadowAlpha, *alpha, aov::kNoShadow));
        }
    }
    if (const auto layers = value(aov::kMetaLayers)) {
        if (*layers != "on" && *layers != "off")
            throw contradiction(
                fmt::format("{} is '{}', neither 'on' nor 'off'", aov::kMetaLayers, *layers));
        const bool channel = hasChannel(image, aov::kShadowLayers);
        if ((*layers == "on") != channel)
            throw contradiction(fmt::format("{} is '{}' but the image has {} {} channel",
                                            aov::kMetaLayers, *layers, channel ? "a" : "no",
                                            aov::kShadowLayers));
    }
    return p;
}

/// Every `virtual<id>.<c>` channel must come as R, G and B with a positive id.
void checkVirtualChannels(const ImageHeader& image, const std::string& name) {
    for (const std::string& channel : image.channels) {
        if (!channel.starts_with("virtual")) continue;
        const std::size_t dot = channel.find('.');
        const auto id =
            dot == std::string::npos ? std::nullopt : parseInteger(channel.substr(7, dot - 7));
        const std::string component = dot == std::string::npos ? "" : channel.substr(dot + 1);
        if (!id || *id < 1 || (component != "R" && component != "G" && component != "B"))
            throw Error(name, fmt::format("channel '{}' is not a virtual image's channel "
                                          "(virtual<id>.R/G/B with a positive mirror id)",
                                          channel));
        for (const char c : {'R', 'G', 'B'})
            if (!hasChannel(image, aov::virtualChannel(int(*id), c)))
                throw Error(name, fmt::format("channel '{}' is there but '{}' is not: a virtual "
                                              "image has R, G and B",
                                              channel, aov::virtualChannel(int(*id), c)));
    }
}

std::string formatOffsets(const std::vector<std::pair<float, float>>& offsets) {
    std::string text;
    for (const auto& [x, y] : offsets)
        text += (text.empty() ? "" : ";") + aov::formatFloat(x) + "," + aov::formatFloat(y);
    return text;
}

std::string alphaText(const Provenance& p) {
    return p.alpha ? aov::formatFloat(*p.alpha) : std::string(aov::kNoShadow);
}

}  // namespace

ProvenanceReport checkProvenance(const ImageHeader& reference, const ImageHeader& test,
                                 const CompareConfig& config, std::vector<std::string>& notes) {
    const std::string& refName = config.referenceName;
    const std::string& testName = config.testName;
    const Provenance ref = readProvenance(reference, refName);
    const Provenance tst = readProvenance(test, testName);
    checkVirtualChannels(reference, refName);
    checkVirtualChannels(test, testName);

    ProvenanceReport report;
    report.referenceKnown = ref.known;
    report.testKnown = tst.known;
    report.referenceMaxDepth = ref.maxDepth;
    report.testMaxDepth = tst.maxDepth;
    if (ref.alpha)
        report.shadowAlpha = *ref.alpha;
    else if (!ref.alphaGiven && tst.alpha)
        report.shadowAlpha = *tst.alpha;

    for (const auto& [p, name] : {std::pair{&ref, &refName}, std::pair{&tst, &testName}})
        if (!p->known)
            notes.push_back(
                fmt::format("{} has no stencilref metadata: its provenance (scene, "
                            "sampling, renderer) is unknown",
                            *name));
    if (!ref.known || !tst.known) return report;

    if (ref.spp && tst.spp && (*ref.spp != *tst.spp || ref.offsets != tst.offsets))
        throw Error(testName,
                    fmt::format("sampling differs: spp {} (offsets {}) here, spp {} (offsets {}) "
                                "in {}; pixels sampled differently cannot be compared",
                                *tst.spp, formatOffsets(tst.offsets), *ref.spp,
                                formatOffsets(ref.offsets), refName));
    if (ref.sceneHash && tst.sceneHash && *ref.sceneHash != *tst.sceneHash) {
        if (!config.force)
            throw Error(testName, fmt::format("made from a different scene (sceneHash {}, {} has "
                                              "{}); refused unless forced (--force)",
                                              *tst.sceneHash, refName, *ref.sceneHash));
        notes.push_back(
            fmt::format("forced: the images come from different scenes (sceneHash "
                        "{} and {})",
                        *ref.sceneHash, *tst.sceneHash));
    }
    if (ref.alphaGiven && tst.alphaGiven && ref.alpha != tst.alpha) {
        if (!config.force)
            throw Error(testName,
                        fmt::format("shadow alpha differs ({} here, {} in {}); refused unless "
                                    "forced (--force)",
                                    alphaText(tst), alphaText(ref), refName));
        notes.push_back(
            fmt::format("forced: the shadow alpha differs ({} in the reference, {} "
                        "in the test); the reference's is used",
                        alphaText(ref), alphaText(tst)));
    }
    if (ref.maxDepth && tst.maxDepth && *ref.maxDepth != *tst.maxDepth)
        notes.push_back(
            fmt::format("maxDepth differs ({} in the reference, {} in the test): {}", *ref.maxDepth,
                        *tst.maxDepth,
                        *ref.maxDepth > *tst.maxDepth
                            ? "mirrors seen in mirrors differ by design, the limit of the technique"
                            : "the test draws deeper reflections than the reference"));
    return report;
}

}  // namespace stencilref::compare::detail
