#include "core/aov.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>

#include <fmt/format.h>

#include "core/tool.h"

namespace stencilref {

namespace aov {

// The table is indexed by Aov: each row must sit at its own enumerator.
static_assert([] {
    for (std::size_t i = 0; i < kAovTable.size(); ++i)
        if (std::size_t(kAovTable[i].aov) != i) return false;
    return true;
}());
static_assert(kSharedAovCount == int(Aov::Stencil));

namespace {

/// What every virtual image's channel name starts with.
constexpr const char* kVirtualPrefix = "virtual";

}  // namespace

std::optional<float> parseFloat(std::string_view text) {
    if (text.empty()) return std::nullopt;
    const std::string s(text);
    char* end = nullptr;
    const float value = std::strtof(s.c_str(), &end);
    if (end != s.c_str() + s.size() || !std::isfinite(value)) return std::nullopt;
    return value;
}

std::string virtualChannel(int mirrorObjectId, char component) {
    return fmt::format("{}{}.{}", kVirtualPrefix, mirrorObjectId, component);
}

bool looksLikeVirtualChannel(std::string_view name) { return name.starts_with(kVirtualPrefix); }

std::optional<VirtualChannel> parseVirtualChannel(std::string_view name) {
    if (!looksLikeVirtualChannel(name)) return std::nullopt;
    const std::string_view rest = name.substr(std::string_view(kVirtualPrefix).size());
    const std::size_t dot = rest.find('.');
    if (dot == std::string_view::npos || dot + 2 != rest.size()) return std::nullopt;
    VirtualChannel v;
    v.component = rest[dot + 1];
    const char* end = rest.data() + dot;
    const auto [ptr, ec] = std::from_chars(rest.data(), end, v.mirrorObjectId);
    if (dot == 0 || ec != std::errc() || ptr != end || v.mirrorObjectId < 1 ||
        (v.component != 'R' && v.component != 'G' && v.component != 'B'))
        return std::nullopt;
    return v;
}

std::string formatFloat(float value) {
    // fmt's default float format is the shortest decimal that round-trips (Dragonbox).
    return fmt::format("{}", value);
}

std::string formatOffsets(std::span<const glm::vec2> offsets) {
    std::string text;
    for (const glm::vec2& offset : offsets) {
        if (!text.empty()) text += ';';
        text += formatFloat(offset.x) + ',' + formatFloat(offset.y);
    }
    return text;
}

std::optional<std::vector<glm::vec2>> parseOffsets(std::string_view text, std::string* bad) {
    std::vector<glm::vec2> offsets;
    for (std::size_t start = 0;;) {
        const std::size_t end = std::min(text.find(';', start), text.size());
        const std::string_view pair = text.substr(start, end - start);
        const std::size_t comma = pair.find(',');
        const auto x = comma == std::string_view::npos || pair.find(',', comma + 1) != pair.npos
                           ? std::nullopt
                           : parseFloat(pair.substr(0, comma));
        const auto y = x ? parseFloat(pair.substr(comma + 1)) : std::nullopt;
        if (!x || !y || *x < 0.0f || *x >= 1.0f || *y < 0.0f || *y >= 1.0f) {
            if (bad) *bad = std::string(pair);
            return std::nullopt;
        }
        offsets.emplace_back(*x, *y);
        if (end == text.size()) return offsets;
        start = end + 1;
    }
}

void writeCommonMetadata(std::map<std::string, std::string>& metadata,
                         const Provenance& provenance) {
    metadata[kMetaRenderer] = provenance.renderer;
    metadata[kMetaSpp] = std::to_string(provenance.spp);
    metadata[kMetaOffsets] = formatOffsets(provenance.sampleOffsets);
    metadata[kMetaMaxDepth] = std::to_string(provenance.maxDepth);
    metadata[kMetaLayers] = provenance.layers ? "on" : "off";
    metadata[kMetaSceneFile] = provenance.sceneFile;
    metadata[kMetaSceneHash] = provenance.sceneHash;
    metadata[kMetaShadowAlpha] =
        provenance.shadowAlpha ? formatFloat(*provenance.shadowAlpha) : kNoShadow;
    metadata[kMetaToolVersion] = toolVersion();
    metadata[kMetaCpuIsa] = cpuIsa();
}

}  // namespace aov

}  // namespace stencilref
