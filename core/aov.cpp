#include "core/aov.h"

#include <fmt/format.h>

namespace stencilref {

namespace aov {

std::string virtualChannel(int mirrorObjectId, char component) {
    return fmt::format("virtual{}.{}", mirrorObjectId, component);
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

std::string formatOffsets(std::span<const glm::vec2> offsets) {
    // 9 significant digits are enough to read every float back exactly (%.9g, as printf).
    std::string text;
    for (const glm::vec2& offset : offsets) {
        if (!text.empty()) text += ';';
        text += fmt::format("{:.9g},{:.9g}", double(offset.x), double(offset.y));
    }
    return text;
}

}  // namespace stencilref
