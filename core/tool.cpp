#include "core/tool.h"

namespace stencilref {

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
