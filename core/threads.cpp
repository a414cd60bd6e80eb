#include "core/threads.h"

#include <algorithm>

#include <tbb/info.h>

namespace stencilref {

int usableThreads(int requested) {
    // The concurrency of TBB's default arena: the cores of this process's affinity mask.
    const int cores = std::max(1, tbb::info::default_concurrency());
    return requested > 0 ? std::min(requested, cores) : cores;
}

}  // namespace stencilref
