#include "core/aov.h"

#include <fmt/format.h>

namespace stencilref {

namespace aov {

// The table is indexed by Aov: each row must sit at its own enumerator.
static_assert([] {
    for (std::size_t i = 0; i < kAovTable.size(); ++i)
        if (std::size_t(kAovTable[i].aov) != i) return false;
    return true;
}());
static_assert(kSharedAovCount == int(Aov::Stencil));

std::string virtualChannel(int mirrorObjectId, char component) {
    return fmt::format("virtual{}.{}", mirrorObjectId, component);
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

const char* toolVersion() { return STENCILREF_VERSION; }

std::string cpuIsa() {
#if defined(__x86_64__) || defined(__i386__)
    // __builtin_cpu_supports reads data that __builtin_cpu_init fills; calling it here keeps
    // the answer right even if this runs before the runtime's own initialisation.
    __builtin_cpu_init();
    if (__builtin_cpu_supports("avx512f")) return "avx512";
    if (__builtin_cpu_supports("avx2")) return "avx2";
    if (__builtin_cpu_supports("avx")) return "avx";
    if (__builtin_cpu_supports("sse4.2")) return "sse4.2";
    return "sse2";  // the x86-64 baseline
#else
    return "generic";
#endif
}

}  // namespace stencilref
