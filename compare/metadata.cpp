// The pair's provenance: each image's stencilref metadata is read and checked for
// self-contradiction, then the two are held against each other. Different sampling is always
// refused (the images are not comparable pixel by pixel); a different scene or shadow alpha is
// refused unless forced; a different mirror depth is compared and reported.

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include <fmt/format.h>

#include "compare/detail/metadata.h"
#include "core/aov.h"
#include "core/error.h"

namespace stencilref::compare::detail {

namespace {

/// One image's metadata, parsed.
struct ImageMetadata {
    bool known = false;  ///< it has at least one stencilref key
    std::optional<int> spp;
    std::vector<glm::vec2> offsets;
    std::optional<int> maxDepth;
    std::optional<std::string> sceneHash;
    bool alphaGiven = false;     ///< shadowAlpha is present
    std::optional<float> alpha;  ///< its value; nullopt with alphaGiven for "none"
};

bool hasChannel(const ImageInfo& image, const std::string& name) {
    return std::find(image.channels.begin(), image.channels.end(), name) != image.channels.end();
}

std::optional<long> parseInteger(const std::string& text) {
    long value = 0;
    const char* end = text.data() + text.size();
    const auto [ptr, ec] = std::from_chars(text.data(), end, value);
    if (ec != std::errc() || ptr != end || text.empty()) return std::nullopt;
    return value;
}

/// A count of the metadata (spp, maxDepth) within `lo`..int's range: what a renderer may write
/// is the renderer's limit to check (scenes/limits.h); an image only has to be self-consistent.
std::optional<int> parseCount(const std::string& text, long lo) {
    const auto n = parseInteger(text);
    if (!n || *n < lo || *n > std::numeric_limits<int>::max()) return std::nullopt;
    return int(*n);
}

ImageMetadata readProvenance(const ImageInfo& image, const std::string& name,
                             std::vector<std::string>& notes) {
    ImageMetadata p;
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
        p.spp = parseCount(*spp, 1);
        if (!p.spp)
            throw contradiction(
                fmt::format("{} is '{}', not a positive integer", aov::kMetaSpp, *spp));
        std::string bad;
        auto parsed = aov::parseOffsets(*offsets, &bad);
        if (!parsed)
            throw contradiction(
                fmt::format("{} holds '{}', not an offset x,y in [0,1)²", aov::kMetaOffsets, bad));
        p.offsets = std::move(*parsed);
        if (p.offsets.size() != std::size_t(*p.spp))
            throw contradiction(fmt::format("{} is {} but {} lists {} offsets", aov::kMetaSpp,
                                            *p.spp, aov::kMetaOffsets, p.offsets.size()));
    }
    if (const auto depth = value(aov::kMetaMaxDepth)) {
        p.maxDepth = parseCount(*depth, 0);
        if (!p.maxDepth)
            throw contradiction(
                fmt::format("{} is '{}', not a non-negative integer", aov::kMetaMaxDepth, *depth));
    }
    if (const auto hash = value(aov::kMetaSceneHash)) p.sceneHash = *hash;
    if (const auto alpha = value(aov::kMetaShadowAlpha)) {
        p.alphaGiven = true;
        if (*alpha != aov::kNoShadow) {
            p.alpha = aov::parseFloat(*alpha);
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
        if (*layers == "on" && !channel)
            // A converted copy (`oiiotool s.exr --ch R,G,B -o s.png`) keeps the metadata of
            // channels it dropped: what describes the file's own colour still holds.
            notes.push_back(
                fmt::format("{}: its metadata says {} is 'on' but the file has no {} "
                            "channel (a converted copy keeps the metadata of channels "
                            "it dropped): set aside, the image is compared as colour "
                            "only",
                            name, aov::kMetaLayers, aov::kShadowLayers));
        else if ((*layers == "on") != channel)
            throw contradiction(fmt::format("{} is '{}' but the image has {} {} channel",
                                            aov::kMetaLayers, *layers, channel ? "a" : "no",
                                            aov::kShadowLayers));
    }
    return p;
}

/// Every `virtual<id>.<c>` channel must come as R, G and B with a positive id.
void checkVirtualChannels(const ImageInfo& image, const std::string& name) {
    for (const std::string& channel : image.channels) {
        if (!aov::looksLikeVirtualChannel(channel)) continue;
        const auto parsed = aov::parseVirtualChannel(channel);
        if (!parsed)
            throw Error(name, fmt::format("channel '{}' is not a virtual image's channel "
                                          "(virtual<id>.R/G/B with a positive mirror id)",
                                          channel));
        for (const char c : {'R', 'G', 'B'})
            if (!hasChannel(image, aov::virtualChannel(parsed->mirrorObjectId, c)))
                throw Error(name,
                            fmt::format("channel '{}' is there but '{}' is not: a virtual "
                                        "image has R, G and B",
                                        channel, aov::virtualChannel(parsed->mirrorObjectId, c)));
    }
}

std::string alphaText(const ImageMetadata& p) {
    return p.alpha ? aov::formatFloat(*p.alpha) : std::string(aov::kNoShadow);
}

}  // namespace

ProvenanceReport checkProvenance(const ImageInfo& reference, const ImageInfo& test,
                                 const CompareConfig& config, std::vector<std::string>& notes) {
    const std::string& refName = config.referenceName;
    const std::string& testName = config.testName;
    const ImageMetadata ref = readProvenance(reference, refName, notes);
    const ImageMetadata tst = readProvenance(test, testName, notes);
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
                                *tst.spp, aov::formatOffsets(tst.offsets), *ref.spp,
                                aov::formatOffsets(ref.offsets), refName));
    if (ref.sceneHash && tst.sceneHash && *ref.sceneHash != *tst.sceneHash) {
        if (!config.force)
            throw ForceableError(testName,
                                 fmt::format("made from a different scene (sceneHash {}, {} has "
                                             "{}); refused unless forced",
                                             *tst.sceneHash, refName, *ref.sceneHash));
        notes.push_back(
            fmt::format("forced: the images come from different scenes (sceneHash "
                        "{} and {})",
                        *ref.sceneHash, *tst.sceneHash));
    }
    if (ref.alphaGiven && tst.alphaGiven && ref.alpha != tst.alpha) {
        if (!config.force)
            throw ForceableError(testName,
                                 fmt::format("shadow alpha differs ({} here, {} in {}); refused "
                                             "unless forced",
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
